// The TEST HOOK decorators of iiwa-mpc --inject-fault (loop/fault_injection.hpp) and what the control
// cycle makes of their faults: a NaN command is caught by the guard (damped hold, finite torque on the
// wire), a measurement spike never reaches the controller, a stall really takes its time; the spec
// parser names bad parts. And the in-process simulated robot's safety stop through SimTransport: after
// a torque beyond a joint's limit it refuses commands (may_command false, nothing applied), the cycle
// counts the interruption and the transport the stop.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <solver/iiwa_robot.hpp>
#include <memory>

#include "loop/cycle.hpp"
#include "loop/fault_injection.hpp"
#include "loop/sim_transport.hpp"

namespace {

using control::VectorQ;
const VectorQ kQ0 = (VectorQ() << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0).finished();

// A controller that asks for gravity plus a constant torque.
class ConstController final : public control::Controller {
 public:
  VectorQ extra = VectorQ::Constant(1.0);
  int feedbacks = 0;
  const char* name() const noexcept override { return "const"; }
  bool init(const control::JointState&) override { return true; }
  control::TickStatus feedback(double, const control::JointState& x, control::Command& cmd) noexcept override {
    ++feedbacks;
    solver::iiwa14_robot().gravity(x.q, cmd.gravity);
    cmd.tau = cmd.gravity + extra;
    return control::TickStatus::Ok;
  }
};

safety::CommandGuard make_guard() {
  safety::GuardConfig g;
  g.min_hold_cycles = 3;
  return safety::CommandGuard(g, solver::iiwa14_limits(), solver::iiwa14_robot());
}

loop::FaultSpec spec(const std::string& text) {
  loop::FaultSpec f;
  std::string why;
  EXPECT_TRUE(loop::parse_fault_spec(text, f, why)) << text << ": " << why;
  return f;
}

rt::WakeResult now_wake() {
  rt::WakeResult w;
  w.deadline_ns = w.wake_ns = w.next_deadline_ns = rt::monotonic_ns();
  return w;
}

TEST(FaultHooks, SpecsParseAndBadOnesAreNamed) {
  const loop::FaultSpec n = spec("nan@2.0+0.05");
  EXPECT_EQ(n.kind, loop::InjectedFault::SolverNan);
  EXPECT_DOUBLE_EQ(n.start_s, 2.0);
  EXPECT_DOUBLE_EQ(n.duration_s, 0.05);
  const loop::FaultSpec s = spec("stall@1.5:20");
  EXPECT_EQ(s.kind, loop::InjectedFault::ComputeStall);
  EXPECT_DOUBLE_EQ(s.value, 20.0);
  EXPECT_DOUBLE_EQ(s.duration_s, 0.0);
  const loop::FaultSpec p = spec("spike@3:0.2:7");
  EXPECT_EQ(p.kind, loop::InjectedFault::MeasurementSpike);
  EXPECT_EQ(p.joint, 6);
  EXPECT_DOUBLE_EQ(p.value, 0.2);
  loop::FaultSpec f;
  std::string why;
  EXPECT_FALSE(loop::parse_fault_spec("boom@1", f, why));
  EXPECT_NE(why.find("KIND"), std::string::npos);
  EXPECT_FALSE(loop::parse_fault_spec("nan", f, why));
  EXPECT_FALSE(loop::parse_fault_spec("nan@-1", f, why));
  EXPECT_NE(why.find("START"), std::string::npos);
  EXPECT_FALSE(loop::parse_fault_spec("spike@1:0.3:8", f, why));
  EXPECT_NE(why.find("JOINT"), std::string::npos);
  EXPECT_FALSE(loop::parse_fault_spec("stall@1:0", f, why));
  EXPECT_FALSE(loop::parse_fault_spec("nan@1x", f, why));
}

// The simulated arm in-process, the guard, the hooked controller and transport: the run of cycles.
struct HookRig {
  sim::RobotSim robot{sim::SimConfig{}};
  std::unique_ptr<loop::Transport> transport;
  std::unique_ptr<loop::FaultInjectingController> controller;
  ConstController* inner = nullptr;
  safety::CommandGuard guard = make_guard();
  loop::Measurement first;
  explicit HookRig(std::vector<loop::FaultSpec> faults) {
    auto c = std::make_unique<ConstController>();
    inner = c.get();
    controller = std::make_unique<loop::FaultInjectingController>(std::move(c), faults);
    transport = std::make_unique<loop::FaultInjectingTransport>(
        std::make_unique<loop::SimTransport>(robot, control::JointState{kQ0, VectorQ::Zero()}), faults, 1e-3);
    std::string e;
    EXPECT_TRUE(transport->start(0, first, e)) << e;
  }
};

TEST(FaultHooks, ANanCommandIsCaughtByTheGuardAndNeverReachesTheRobot) {
  HookRig r({spec("nan@0.0095+0.005")});
  loop::ControlCycle<> cycle(*r.transport, *r.controller, r.guard, r.first);
  int holds = 0;
  for (int k = 0; k < 30; ++k) {
    const loop::CycleRecord& c = cycle.run(now_wake());
    for (int j = 0; j < 7; ++j) ASSERT_TRUE(std::isfinite(c.tau_sent[j])) << k;
    holds += c.hold;
  }
  EXPECT_EQ(r.controller->counters().nan_ticks, 5u);  // t = 10 .. 14 ms
  EXPECT_EQ(r.guard.counters().trips_by_reason[static_cast<std::size_t>(safety::GuardReason::CommandNonFinite)], 5u);
  EXPECT_EQ(holds, 5 + 2);  // each NaN cycle and min_hold_cycles (3) after the last
  EXPECT_FALSE(r.robot.safety_stopped());  // the robot only ever got finite, limited torques
  EXPECT_EQ(cycle.counters().commanding_interrupted, 0u);
}

TEST(FaultHooks, AMeasurementSpikeNeverReachesTheController) {
  HookRig r({spec("spike@0.0045:0.3:4")});
  loop::ControlCycle<> cycle(*r.transport, *r.controller, r.guard, r.first);
  for (int k = 0; k < 20; ++k) cycle.run(now_wake());
  const auto& t = dynamic_cast<const loop::FaultInjectingTransport&>(*r.transport);
  EXPECT_EQ(t.counters_injected().spikes, 1u);
  EXPECT_EQ(r.guard.counters().trips, 1u);
  EXPECT_EQ(r.guard.counters().first_trip.reason, safety::GuardReason::VelocityOutOfRange);
  EXPECT_EQ(r.guard.counters().first_trip.joint, 3);
  EXPECT_EQ(r.inner->feedbacks, 19);  // every cycle but the spiked one
  EXPECT_FALSE(r.robot.safety_stopped());
}

TEST(FaultHooks, AStallTakesItsTime) {
  HookRig r({spec("stall@0:2")});
  loop::ControlCycle<> cycle(*r.transport, *r.controller, r.guard, r.first);
  const auto t0 = std::chrono::steady_clock::now();
  cycle.run(now_wake());
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(ms, 2.0);  // a spin until 2 ms have passed: a lower bound, not a timing target
  EXPECT_EQ(r.controller->counters().stall_ticks, 1u);
  cycle.run(now_wake());
  EXPECT_EQ(r.controller->counters().stall_ticks, 1u);  // once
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
