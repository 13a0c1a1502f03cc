#!/usr/bin/env bash
# Step can_ur5: the can step (steps/can.sh: the same programs, rate, duration, injected frames and checks,
# among them every judged arrival within 5 mm) for the UR5, a six-joint arm: iiwa-drive-sim --robot ur5 (its
# six drives, CAN nodes 1-6, rated torques its URDF effort limits, around the simulated UR5) and iiwa-mpc
# --robot ur5 --transport can (the six-joint controller; the bus from the registry: six nodes named
# shoulder_pan_joint .. wrist_3_joint) on robot/tasks/ur5_pick_place.yaml. The injected feedback of node 8
# is a node this bus does not have, as on the seven-node buses. Summary section can_ur5 (with robot and
# node_count).
source "$HIL_TOOLS/steps/lib.sh"
rc=0
HIL_CAN_ROBOT=ur5 HIL_CAN_TASK=ur5_pick_place.yaml bash "$HIL_TOOLS/steps/can.sh" || rc=$?
as_section can can_ur5
exit "$rc"
