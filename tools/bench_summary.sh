#!/usr/bin/env bash
# make bench-summary: the deployable iiwa-bench (BUILD/bin/iiwa-bench) on each of its ISA paths that this
# CPU has (--isa avx512, --isa avx2; cmake/isa_paths.cmake), pinned to the last CPU, the routines with 5
# repetitions and the ticks / cold solves with 3, after 10 s of oslat on that CPU; then
# tools/bench_summary.py's table per path.
# A build without ISA paths (BENCH_ISA=native) runs its one path and is judged by the avx512 bounds.
set -euo pipefail
build=${1:?usage: tools/bench_summary.sh BUILD}
bench=$build/bin/iiwa-bench
here=$(cd "$(dirname "$0")" && pwd)
d=$(mktemp -d)
trap 'rm -rf "$d"' EXIT
cpu=$(( $(nproc) - 1 ))
units='^(ee_|rnea|gravity|nle|crba|minv|aba|node_pass|panda/|ur5/)'
ticks='^(mpc_tick_n30|mpc_tick_n100|mpc_tick_n30_threads2|mpc_tick_n100_threads2|mpc_feedback_n30|mpc_feedback_n100|BM_fddp_iteration_n30|BM_cold_solve/.*)$|^mpc_controller_tick/(cl|panda_cl|ur5_cl)_n30/'
run_path() {  # PATH_NAME ISA_ARGS...
  local name=$1; shift
  taskset -c "$cpu" "$bench" "$@" --benchmark_filter="$units" --benchmark_repetitions=5 \
    --benchmark_report_aggregates_only=true --benchmark_format=json >"$d/$name-unit.json" 2>/dev/null
  taskset -c "$cpu" "$bench" "$@" --benchmark_filter="$ticks" --benchmark_repetitions=3 \
    --benchmark_report_aggregates_only=true --benchmark_format=json >"$d/$name-tick.json" 2>/dev/null
  args+=(--path "$name" "$d/$name-unit.json" "$d/$name-tick.json")
}
# The CPU's own stalls first (rt-tests' oslat: a busy loop reading the TSC, 1-us buckets up to 64 us): what
# the machine alone adds to a tick, beside each p99 target.
args=()
if oslat -c "$cpu" -D 10 -b 64 -q --json="$d/oslat.json" >/dev/null 2>"$d/oslat.err"; then
  args+=(--machine "$d/oslat.json")
else
  echo "bench-summary: the CPU's own stalls are not measured (oslat on CPU $cpu: $(head -n1 "$d/oslat.err"))"
fi
if "$bench" --version >/dev/null 2>&1 && "$bench" --version | grep -q '^isa paths:'; then
  for path in avx512 avx2; do
    if "$bench" --isa "$path" --version >/dev/null 2>"$d/why"; then
      run_path "$path" --isa "$path"
    else
      echo "bench-summary: the $path path does not run here: $(cat "$d/why")"
    fi
  done
else
  run_path avx512
fi
/usr/bin/python3 "$here/bench_summary.py" "${args[@]}"
