#!/bin/sh
# fig6.sh [BIN_DIR [RESULTS_DIR]]: see tools/experiments/README.md.
exec "$(dirname "$0")/_run.sh" fig6 "$@"
