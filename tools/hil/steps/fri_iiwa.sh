#!/usr/bin/env bash
# Step fri_iiwa: the fri step (steps/fri.sh: the same programs, rate, duration and checks, among them every
# judged arrival within 5 mm) against the realistic arm, iiwa-robot-sim --plant iiwa (friction, inertia and
# gravity-model error, sensors, delay; sim/README.md), with the offset-free MPC, iiwa-mpc
# --disturbance-observer on (control/README.md). Summary section fri_iiwa.
source "$HIL_TOOLS/steps/lib.sh"
rc=0
HIL_PLANT=iiwa HIL_MPC_ARGS="--disturbance-observer on" bash "$HIL_TOOLS/steps/fri.sh" || rc=$?
as_section fri fri_iiwa
exit "$rc"
