#!/usr/bin/env bash
# Step can_panda: the can step (steps/can.sh: the same programs, rate, duration, injected frames and checks,
# among them every judged arrival within 5 mm) for the Franka Panda: iiwa-drive-sim --robot panda (its
# seven drives, rated torques its URDF effort limits, around the simulated Panda) and iiwa-mpc --robot
# panda --transport can (the bus from the registry: seven nodes named panda_joint1-7) on
# robot/tasks/panda_pick_place.yaml. Summary section can_panda (with robot and node_count).
source "$HIL_TOOLS/steps/lib.sh"
rc=0
HIL_CAN_ROBOT=panda HIL_CAN_TASK=panda_pick_place.yaml bash "$HIL_TOOLS/steps/can.sh" || rc=$?
as_section can can_panda
exit "$rc"
