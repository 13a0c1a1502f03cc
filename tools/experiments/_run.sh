#!/bin/sh
# Common wrapper: _run.sh EXPERIMENT [BIN_DIR [RESULTS_DIR]]  (defaults: build/bin, results/experiments).
# Runs tools/experiments/experiments.py with Debian's python3 (it has python3-matplotlib).
set -eu
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
exp=$1
bin=${2:-$repo/build/bin}
out=${3:-$repo/results/experiments}
for tool in iiwa-sim iiwa-tsid-vs-ocp; do
  if [ ! -x "$bin/$tool" ]; then
    echo "$0: $bin/$tool not found (build it: cmake --build <build dir> --target iiwa-sim iiwa-tsid-vs-ocp)" >&2
    exit 2
  fi
done
exec /usr/bin/python3 "$here/experiments.py" "$exp" --bin "$bin" --out "$out" --jobs "${JOBS:-2}"
