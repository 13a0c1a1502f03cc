#!/usr/bin/env bash
# The main job (make demo): the closed-loop MPC on the paper's pick-and-place task for 10 simulated
# seconds at 1 kHz (no real-time pacing: as fast as the machine allows), a one-screen summary and plots.
#   tools/demo/run.sh [BUILD_DIR] [RESULTS_DIR]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build}
out=${2:-$root/results/demo}
mkdir -p "$out"

echo "== closed-loop MPC, pick-and-place (robot/tasks/pick_place.yaml), 10 s at 1 kHz in simulation"
start=$(date +%s%N)
status=0
"$build/bin/iiwa-sim" --controller cl --duration 10 --quiet \
  --json "$out/summary.json" --csv "$out/log.csv" || status=$?
end=$(date +%s%N)
if [ ! -s "$out/summary.json" ]; then
  echo "demo: iiwa-sim failed (exit $status)" >&2
  exit 1
fi
/usr/bin/python3 "$root/tools/demo/report.py" "$out" --wall-ms $(( (end - start) / 1000000 ))
exit "$status"
