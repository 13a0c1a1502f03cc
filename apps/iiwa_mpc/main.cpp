// iiwa-mpc: the deployable controller, one static binary for the PREEMPT_RT machine next to the robot.
// The MPC (closed loop by default, open-loop MPC or TSID selectable) in a SCHED_FIFO loop on absolute
// CLOCK_MONOTONIC deadlines behind one of two transports:
//   --transport fri : the FRI client role, as on the real robot: binds UDP --port, waits for the robot's
//                     monitoring messages and answers each one to its sender;
//   --transport can : the CANopen master of the robot's CiA 402 drives, one per joint (--robot: seven for the
//                     iiwa and the Panda, six for the UR5), on a SocketCAN CAN FD bus (--can-if, e.g. vcan0
//                     with iiwa-drive-sim behind it), the whole torque on the wire; --can-log writes the bus
//                     in candump -L format from a non-real-time thread.
// The controller is the one of the robot's joint count, picked once at start-up (program.hpp).
// What it does and its exit codes: program.hpp. Bring-up without a robot and fault injection are in
// iiwa-mpc-bringup (apps/bringup/), not here.
#include "program.hpp"

constexpr const char* kHelp =
    "iiwa-mpc: 1 kHz full-dynamics MPC for the KUKA LBR iiwa 14 (FRI client or CAN FD drive bus). Examples:\n"
    "  iiwa-mpc --transport fri --port 30200 --duration 10 --rt warn --report report.json\n"
    "  iiwa-mpc --transport can --can-if vcan0 --duration 10 --rt enforce --report r.json --can-log bus.log\n"
    "  iiwa-mpc --robot ur5 --config robot/tasks/ur5_pick_place.yaml --transport can --can-if vcan0 --duration 10";

int main(int argc, char** argv) { return iiwa_mpc::run_program(iiwa_mpc::deployable_program("iiwa-mpc", kHelp), argc, argv); }
