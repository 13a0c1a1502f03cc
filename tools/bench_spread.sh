#!/bin/bash
# The spread of iiwa-bench's figures between processes: PROCS processes of one binary in a row, pinned to
# one CPU, each taking the median of REPS repetitions; per benchmark the median of the processes and
# their spread (max / min - 1) for the wall time, the CPU time and the p50 / p99 counters.
#   tools/bench_spread.sh BIN FILTER [PROCS=5] [REPS=3] [extra iiwa-bench flags...]
# Under load (other tenants on the machine), the wall time of a benchmark includes the time it was
# switched out; cpu_time and the per-call p50 are the comparable figures then (bench/README.md).
set -euo pipefail
if [ $# -lt 2 ]; then echo "usage: $0 BIN FILTER [PROCS] [REPS] [flags...]" >&2; exit 2; fi
BIN=$1; FILTER=$2; PROCS=${3:-5}; REPS=${4:-3}; shift $(( $# < 4 ? $# : 4 ))
[ -x "$BIN" ] || { echo "$0: $BIN: not an executable" >&2; exit 2; }
case $PROCS$REPS in *[!0-9]*) echo "$0: PROCS and REPS must be whole numbers" >&2; exit 2;; esac
[ "$PROCS" -ge 1 ] && [ "$REPS" -ge 2 ] || { echo "$0: PROCS >= 1 and REPS >= 2 (the median of the repetitions)" >&2; exit 2; }
CPU=${BENCH_CPU:-$(( $(nproc) - 1 ))}
OUT=$(mktemp -d); trap 'rm -rf "$OUT"' EXIT
echo "# $(date -u +%FT%TZ) $BIN filter '$FILTER' procs $PROCS reps $REPS cpu $CPU flags '$*' load: $(cut -d' ' -f1-3 /proc/loadavg)"
for p in $(seq "$PROCS"); do
  taskset -c "$CPU" "$BIN" "$@" --benchmark_filter="$FILTER" --benchmark_repetitions="$REPS" \
    --benchmark_report_aggregates_only=true --benchmark_format=json >"$OUT/$p.json" 2>/dev/null
done
/usr/bin/python3 - "$OUT" "$PROCS" <<'PY'
import json, sys, statistics as st
out, P = sys.argv[1], int(sys.argv[2])
runs = []
for p in range(1, P + 1):
    r = {}
    for b in json.load(open(f"{out}/{p}.json"))["benchmarks"]:
        if b.get("aggregate_name") != "median": continue
        scale = {"ns": 1e-3, "us": 1.0, "ms": 1e3}[b.get("time_unit", "ns")]
        f = {"wall_us": b["real_time"] * scale, "cpu_us": b["cpu_time"] * scale}
        for k in ("p50_us", "p99_us"):
            if k in b: f[k] = b[k]
        r[b["run_name"]] = f
    runs.append(r)
print(f"{'benchmark':58s} {'figure':7s} {'median':>10s} {'min':>10s} {'max':>10s} spread")
for name in runs[0]:
    for k in runs[0][name]:
        v = [r[name][k] for r in runs if name in r]
        print(f"{name:58s} {k:7s} {st.median(v):10.3f} {min(v):10.3f} {max(v):10.3f} {100 * (max(v) / min(v) - 1):5.1f} %")
PY
