#!/usr/bin/env bash
# make soak: CYCLES cycles of the controller loop (iiwa-mpc-bringup --transport sim --pace none: the in-process
# arm, the MPC, the guard and the whole cycle back to back, no sleeping), then the checks of a soak:
# 0 heap allocations and 0 page faults after warm-up, resident memory flat (within +-1 % from the
# end of warm-up to the end), and the tail of the compute distribution (the cycle statistics are a
# fixed-size histogram plus the last 20 000 samples: memory does not grow with the run). Writes
# OUT/soak.json (the report) and OUT/summary.txt; exit 1 if a check fails.
#   tools/soak.sh BUILD CYCLES OUT
set -euo pipefail
build="${1:?usage: soak.sh BUILD CYCLES OUT}" cycles="${2:?}" out="${3:?}"
mkdir -p "$out"
warmup=10000
start=$(date +%s)
"$build/bin/iiwa-mpc-bringup" --transport sim --pace none --cycles "$cycles" --warmup-cycles "$warmup" --rt warn \
  --max-deadline-miss-ratio 1 --report "$out/soak.json" 2>"$out/soak.log" || {
  echo "soak: iiwa-mpc-bringup failed: $(tail -n 3 "$out/soak.log")" >&2
  exit 1
}
secs=$(( $(date +%s) - start ))
/usr/bin/python3 - "$out/soak.json" "$secs" <<'PY' | tee "$out/summary.txt"
import json, sys
j = json.load(open(sys.argv[1]))
c, m = j["compute_us"], j["resident_memory_kb"]
checks = [
    ("allocations after warm-up", j["allocations"], j["allocations"] == 0),
    ("minor page faults after warm-up", j["page_faults"]["minor"], j["page_faults"]["minor"] == 0),
    ("major page faults after warm-up", j["page_faults"]["major"], j["page_faults"]["major"] == 0),
    ("resident memory growth %", round(m["growth_percent"], 3), abs(m["growth_percent"]) <= 1.0),
    ("guard trips", j["guard"]["trips"], j["guard"]["trips"] == 0),
]
print("soak: %d cycles in %s s (%s), status %s" % (j["cycles"], sys.argv[2], j["page_faults"]["scope"], j["status"]))
print("  compute (us): p50 %.1f  p99 %.1f  p99.9 %.1f  p99.99 %.1f  max %.1f  (%s)" % (
    c["p50"], c["p99"], c["p999"], c["p9999"], c["max"], "exact" if c["exact"] else "1 us histogram"))
print("  resident memory: %d kB after warm-up, %d kB at the end" % (m["start"], m["end"]))
ok = True
for name, value, good in checks:
    print("  %-34s %-10s %s" % (name, value, "ok" if good else "FAILED"))
    ok = ok and good
sys.exit(0 if ok else 1)
PY
