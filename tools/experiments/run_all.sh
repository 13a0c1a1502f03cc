#!/bin/sh
# run_all.sh [BIN_DIR [RESULTS_DIR]]: every experiment, then results/experiments/summary.md (`make experiments`).
exec "$(dirname "$0")/_run.sh" all "$@"
