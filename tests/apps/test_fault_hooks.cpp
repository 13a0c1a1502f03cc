// The fault hooks of iiwa-mpc-bringup --inject-fault (apps/bringup/fault_hooks.hpp) and what the control
// cycle makes of their faults: a NaN command is caught by the guard (damped hold, finite torque on the
// wire), a measurement spike never reaches the controller, a stall really takes its time; the spec
// parser names bad parts.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <solver/iiwa_robot.hpp>
#include <memory>

#include <loop/cycle.hpp>
#include <loop/sim_transport.hpp>
#include <nlohmann/json.hpp>

#include "fault_hooks.hpp"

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

bringup::HookFault spec(const std::string& text) {
  bringup::HookFault f;
  std::string why;
  EXPECT_TRUE(bringup::parse_hook_fault(text, 7, f, why)) << text << ": " << why;
  return f;
}

rt::WakeResult now_wake() {
  rt::WakeResult w;
  w.deadline_ns = w.wake_ns = w.next_deadline_ns = rt::monotonic_ns();
  return w;
}

TEST(FaultHooks, SpecsParseAndBadOnesAreNamed) {
  const bringup::HookFault n = spec("nan,start=2.0,dur=0.05");
  EXPECT_EQ(n.kind, bringup::InjectedFault::SolverNan);
  EXPECT_DOUBLE_EQ(n.start_s, 2.0);
  EXPECT_DOUBLE_EQ(n.duration_s, 0.05);
  const bringup::HookFault s = spec("stall,start=1.5,ms=20");
  EXPECT_EQ(s.kind, bringup::InjectedFault::ComputeStall);
  EXPECT_DOUBLE_EQ(s.value, 20.0);
  EXPECT_DOUBLE_EQ(s.duration_s, 0.0);
  EXPECT_DOUBLE_EQ(spec("stall,start=1").value, 5.0);  // the default stall
  const bringup::HookFault p = spec("spike,start=3,rad=0.2,joint=7");
  EXPECT_EQ(p.kind, bringup::InjectedFault::MeasurementSpike);
  EXPECT_EQ(p.joint, 6);
  EXPECT_DOUBLE_EQ(p.value, 0.2);
  const bringup::HookFault d = spec("spike,start=3");
  EXPECT_EQ(d.joint, 3);
  EXPECT_DOUBLE_EQ(d.value, 0.3);
  auto refused = [](const std::string& text, const std::string& named) {
    bringup::HookFault f;
    std::string why;
    EXPECT_FALSE(bringup::parse_hook_fault(text, 7, f, why)) << text;
    EXPECT_NE(why.find(named), std::string::npos) << text << ": " << why;
    EXPECT_NE(why.find("fault '" + text + "'"), std::string::npos) << why;
  };
  refused("boom,start=1", "the kind must be one of nan, stall, spike, not 'boom'");
  refused("nan", "nan needs start=");
  refused("nan,start=-1", "'start' must be a number in [0,");
  refused("spike,start=1,rad=0.3,joint=8", "'joint' must be a whole number in [1, 7]");
  bringup::HookFault six;
  std::string why;
  EXPECT_FALSE(bringup::parse_hook_fault("spike,start=1,joint=7", 6, six, why));  // the UR5's six joints
  EXPECT_NE(why.find("'joint' must be a whole number in [1, 6]"), std::string::npos) << why;
  EXPECT_TRUE(bringup::parse_hook_fault("spike,start=1,joint=6", 6, six, why)) << why;
  refused("stall,start=1,ms=0", "'ms' must be a number in");
  refused("nan,start=1x", "'start' must be a number");
  refused("nan,start=1,joint=2", "nan takes no key 'joint'");
  refused("nan,start=1,start=2", "key 'start' given twice");
  refused("nan@2", "the kind must be one of nan, stall, spike, not 'nan@2'");  // the old grammar
  refused("nan,", "expected KEY=VALUE");
}

// The simulated arm in-process, the guard, the hooked controller and transport: the run of cycles.
struct HookRig {
  sim::RobotSim robot{sim::SimConfig{}};
  std::unique_ptr<loop::Transport> transport;
  std::unique_ptr<bringup::FaultInjectingController> controller;
  ConstController* inner = nullptr;
  safety::CommandGuard guard = make_guard();
  loop::Measurement first;
  explicit HookRig(std::vector<bringup::HookFault> faults) {
    auto c = std::make_unique<ConstController>();
    inner = c.get();
    controller = std::make_unique<bringup::FaultInjectingController>(std::move(c), faults);
    transport = std::make_unique<bringup::FaultInjectingTransport>(
        std::make_unique<loop::SimTransport>(robot, control::JointState{kQ0, VectorQ::Zero()}), faults, 1e-3);
    std::string e;
    EXPECT_TRUE(transport->start(0, first, e)) << e;
  }
};

TEST(FaultHooks, ANanCommandIsCaughtByTheGuardAndNeverReachesTheRobot) {
  HookRig r({spec("nan,start=0.0095,dur=0.005")});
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
  HookRig r({spec("spike,start=0.0045,rad=0.3,joint=4")});
  loop::ControlCycle<> cycle(*r.transport, *r.controller, r.guard, r.first);
  for (int k = 0; k < 20; ++k) cycle.run(now_wake());
  const auto& t = dynamic_cast<const bringup::FaultInjectingTransport&>(*r.transport);
  EXPECT_EQ(t.injected().spikes, 1u);
  nlohmann::json report;
  t.report(report);
  EXPECT_EQ(report.at("test_hook").at("spikes"), 1);
  EXPECT_EQ(r.guard.counters().trips, 1u);
  EXPECT_EQ(r.guard.counters().first_trip.reason, safety::GuardReason::VelocityOutOfRange);
  EXPECT_EQ(r.guard.counters().first_trip.joint, 3);
  EXPECT_EQ(r.inner->feedbacks, 19);  // every cycle but the spiked one
  EXPECT_FALSE(r.robot.safety_stopped());
}

TEST(FaultHooks, AStallTakesItsTime) {
  HookRig r({spec("stall,start=0,ms=2")});
  loop::ControlCycle<> cycle(*r.transport, *r.controller, r.guard, r.first);
  const auto t0 = std::chrono::steady_clock::now();
  cycle.run(now_wake());
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(ms, 2.0);  // a spin until 2 ms have passed: a lower bound, not a timing target
  EXPECT_EQ(r.controller->counters().stall_ticks, 1u);
  cycle.run(now_wake());
  EXPECT_EQ(r.controller->counters().stall_ticks, 1u);  // once
}

}  // namespace
