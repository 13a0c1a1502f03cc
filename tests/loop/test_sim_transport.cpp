// The in-process simulated robot's safety stop through SimTransport: after a torque beyond a joint's
// limit it refuses commands (may_command false, nothing applied), the cycle counts the interruption and
// the transport the stop.
#include <gtest/gtest.h>

#include <solver/iiwa_robot.hpp>

#include "loop/cycle.hpp"
#include "loop/sim_transport.hpp"

namespace {

using control::VectorQ;
const VectorQ kQ0 = (VectorQ() << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0).finished();

// A controller that asks for gravity plus a constant torque.
class ConstController final : public control::Controller {
 public:
  VectorQ extra = VectorQ::Constant(1.0);
  const char* name() const noexcept override { return "const"; }
  bool init(const control::JointState&) override { return true; }
  control::TickStatus feedback(double, const control::JointState& x, control::Command& cmd) noexcept override {
    solver::iiwa14_robot().gravity(x.q, cmd.gravity);
    cmd.tau = cmd.gravity + extra;
    return control::TickStatus::Ok;
  }
};

rt::WakeResult now_wake() {
  rt::WakeResult w;
  w.deadline_ns = w.wake_ns = w.next_deadline_ns = rt::monotonic_ns();
  return w;
}

TEST(SimRobotSafety, AfterASafetyStopTheInProcessRobotRefusesCommands) {
  sim::RobotSim robot{sim::SimConfig{}};
  loop::SimTransport transport(robot, control::JointState{kQ0, VectorQ::Zero()});
  ConstController ctrl;
  safety::GuardConfig gc;
  safety::CommandGuard guard(gc, solver::iiwa14_limits(), solver::iiwa14_robot());
  loop::Measurement first;
  std::string e;
  ASSERT_TRUE(transport.start(0, first, e));
  loop::ControlCycle<> cycle(transport, ctrl, guard, first);
  cycle.run(now_wake());
  EXPECT_TRUE(transport.may_command());
  EXPECT_EQ(transport.state_code(), 4);
  cycle.run(now_wake());  // a guarded command: within every limit
  EXPECT_FALSE(robot.safety_stopped());
  // Beyond it, straight to the transport (as a broken guard would send it):
  VectorQ over = VectorQ::Zero();
  over(5) = 41.0;
  EXPECT_FALSE(transport.send(over));  // applied? no: the robot stopped at this command
  EXPECT_TRUE(robot.safety_stopped());
  EXPECT_FALSE(transport.may_command());
  EXPECT_EQ(transport.state_code(), 1);
  EXPECT_STREQ(transport.state_name(), "safety_stop");
  EXPECT_EQ(transport.counters().safety_stops, 1u);
  const loop::CycleRecord& c = cycle.run(now_wake());
  EXPECT_FALSE(c.commanded);  // refused
  EXPECT_EQ(cycle.counters().commanding_interrupted, 1u);
  EXPECT_EQ(robot.safety().counters().stop.joint, 5);
}

}  // namespace
