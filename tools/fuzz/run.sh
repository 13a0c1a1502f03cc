#!/usr/bin/env bash
# make fuzz: runs every libFuzzer target of BUILD (fuzz_* from tests/fuzz, built with ASan + UBSan)
# for RUNS executions, starting from its seed corpus in tests/fuzz/corpus/<target>/ plus the project's
# own valid inputs; new interesting inputs go to BUILD/corpus/<target>/ (merge the ones worth keeping
# into the seed corpus by hand). A crash, a sanitizer report or a violated invariant stops the target,
# writes the input to BUILD/fuzz-artifacts/ and makes this script exit 1. Prints one line per target:
# executions, seconds, exec/s, corpus size. A target also stops after MAX_SECONDS (default 1200; the
# generator's front end runs urdfdom on every input, ~200 exec/s under ASan): the table then says
# "time limit" and how many executions it reached.
#   tools/fuzz/run.sh BUILD [RUNS [MAX_SECONDS]]
set -uo pipefail
build="${1:?usage: run.sh BUILD [RUNS]}"
runs="${2:-1000000}"
max_seconds="${3:-1200}"
root="$(cd "$(dirname "$0")/../.." && pwd)"
shared="${IIWA_SHARED_DIR:-$root/../shared}"
[[ "$runs" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: RUNS must be a positive integer" >&2; exit 2; }
[[ "$max_seconds" =~ ^[1-9][0-9]*$ ]] || { echo "fuzz: MAX_SECONDS must be a positive integer" >&2; exit 2; }
declare -A extra=(
  [task_yaml]="$root/robot/tasks/pick_place.yaml"
  [problem_json]="$shared/reference/reach_public.json $shared/reference/box_public.json"
  [codegen_frontend]="$root/robot/iiwa14/iiwa14.urdf $root/tests/robots/testarm/testarm.urdf"
)
mkdir -p "$build/fuzz-artifacts" "$build/fuzz-logs"
status=0
printf '%-18s %12s %9s %10s %8s  %s\n' target executions seconds exec/s corpus result
for exe in "$build"/bin/fuzz_*; do
  [[ -x "$exe" && "$exe" != *fuzz_replay_* && "$exe" != *fuzz_make_seeds ]] || continue
  t="$(basename "$exe")"; t="${t#fuzz_}"
  work="$build/corpus/$t"
  mkdir -p "$work"
  seeds=("$root/tests/fuzz/corpus/$t")
  for f in ${extra[$t]:-}; do [[ -f "$f" ]] && cp -n "$f" "$work/"; done
  log="$build/fuzz-logs/$t.log"
  start=$(date +%s.%N)
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    "$exe" -runs="$runs" -max_total_time="$max_seconds" -max_len=4096 -timeout=10 -rss_limit_mb=4096 -print_final_stats=1 \
    -artifact_prefix="$build/fuzz-artifacts/$t-" "$work" "${seeds[@]}" >"$log" 2>&1
  rc=$?
  secs=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { printf "%.0f", b - a }')
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -n 1)
  rate=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -n 1)
  size=$(ls "$work" | wc -l)
  result=ok
  if (( rc != 0 )); then result="FAILED (exit $rc; $log)"; status=1
  elif (( ${execs:-0} < runs )); then result="ok (time limit ${max_seconds} s)"; fi
  printf '%-18s %12s %9s %10s %8s  %s\n' "$t" "${execs:-?}" "$secs" "${rate:-?}" "$size" "$result"
done
exit "$status"
