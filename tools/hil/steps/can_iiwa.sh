#!/usr/bin/env bash
# Step can_iiwa: the can step (steps/can.sh: the same programs, rate, duration, injected frames and checks,
# among them every judged arrival within 5 mm) with the drives around the realistic arm, iiwa-drive-sim
# --plant iiwa (friction, inertia error, sensors, delay; no KUKA gravity model on the drive bus;
# sim/README.md), and the offset-free MPC, iiwa-mpc --disturbance-observer on (control/README.md).
# Summary section can_iiwa.
source "$HIL_TOOLS/steps/lib.sh"
rc=0
HIL_PLANT=iiwa HIL_MPC_ARGS="--disturbance-observer on" bash "$HIL_TOOLS/steps/can.sh" || rc=$?
as_section can can_iiwa
exit "$rc"
