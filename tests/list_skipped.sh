#!/usr/bin/env bash
# list_skipped.sh LOG: the tests the last ctest run counted as skipped, each with the reason it gave
# (GoogleTest: the message of GTEST_SKIP, the lines between "<file>:<line>: Skipped" and
# "[  SKIPPED ]"), read from that run's LOG (BUILD/Testing/Temporary/LastTest.log); "skipped: none"
# when there are none. CTest counts a test as skipped when its SKIP_REGULAR_EXPRESSION matches (the
# LOG then says "Skip regular expression found in output"); gtest_discover_tests sets "\[  SKIPPED \]"
# for every test it discovers. `make test` and `make test-quick` run this after ctest. Exit 0 unless
# LOG cannot be read.
set -euo pipefail
log="${1:?usage: list_skipped.sh LASTTEST_LOG}"
[[ -r "$log" ]] || { echo "skipped: cannot tell, no readable $log" >&2; exit 1; }
awk '
  /^[0-9]+\/[0-9]+ Testing: / { name = substr($0, index($0, "Testing: ") + 9); reason = ""; in_out = 0; in_reason = 0; next }
  /^Output:$/ { in_out = 1; next }
  in_out && /^<end of output>$/ { in_out = 0; in_reason = 0; next }
  in_out && /: Skipped$/ { in_reason = 1; next }
  in_out && in_reason {
    if ($0 ~ /^\[  SKIPPED \]/) in_reason = 0
    else if ($0 != "") reason = reason (reason == "" ? "" : " / ") $0
    next
  }
  /^Skip regular expression found in output/ { skipped[++n] = name ": " (reason == "" ? "(no reason given)" : reason) }
  END {
    if (n == 0) { print "skipped: none"; exit }
    printf "skipped: %d test%s\n", n, n == 1 ? "" : "s"
    for (i = 1; i <= n; ++i) print "  " skipped[i]
  }' "$log"
