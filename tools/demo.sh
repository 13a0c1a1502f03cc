#!/usr/bin/env bash
# The main job (make demo). Until the closed-loop MPC demo exists, it shows what is built:
# the generated dynamics checked against Pinocchio's reference values, and their speed
# against Pinocchio's on this machine.
set -euo pipefail
build=${1:-build}
shared=${IIWA_SHARED_DIR:-$(cd "$(dirname "$0")/.." && pwd)/../shared}

echo "== generated dynamics: $build/generated/iiwa14 (from robot/iiwa14/iiwa14.urdf + robot.yaml)"
echo
echo "== reference check against Pinocchio 3.7: $build/bin/iiwa-dyncheck $shared/reference/iiwa14_pinocchio_public.json"
"$build/bin/iiwa-dyncheck" "$shared/reference/iiwa14_pinocchio_public.json"
echo
echo "== dynamics benchmark (median of 5, ns per call; pinned to the last core)"
json=$(mktemp)
trap 'rm -f "$json"' EXIT
cpu=$(( $(nproc) - 1 ))
taskset -c "$cpu" "$build/bin/iiwa-bench" --benchmark_filter='^(ee_|rnea|gravity|nle|crba|minv|aba)' \
  --benchmark_repetitions=5 --benchmark_report_aggregates_only=true --benchmark_format=json >"$json" 2>/dev/null
/usr/bin/python3 tools/bench_summary.py "$json"
