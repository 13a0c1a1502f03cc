// The simulated robot's safety controller (sim/safety_monitor.hpp) through RobotSim, for each limit:
// a joint beyond its position limit, faster than its velocity limit, a commanded torque beyond the
// joint's limit or not finite. Enforce: the stop latches at the tick of the violation, later commands
// are ignored, the arm brakes to standstill and the brakes hold it; reset() clears it. Observe: the
// episodes are counted (first / last with joint, value and limit) and the arm is not stopped. Within
// the limits nothing trips. No allocation.
#include <gtest/gtest.h>

#include <cmath>
#include <iiwa14/dynamics.hpp>

#include "../support/alloc_counter.hpp"
#include "sim/robot_sim.hpp"

namespace {

using sim::LimitKind;
using sim::RobotSim;
using sim::SafetyMode;
using sim::SimConfig;
using sim::VectorQ;

const VectorQ kQ0 = (VectorQ() << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0).finished();
constexpr double kVmax4 = iiwa14::kVelocityLimit[3];

RobotSim make(SafetyMode mode) {
  SimConfig c;
  c.safety.mode = mode;
  return RobotSim(c);
}

TEST(SafetyMonitor, NothingTripsWithinTheLimits) {
  RobotSim s = make(SafetyMode::Enforce);
  s.reset(kQ0, VectorQ::Constant(0.3));
  VectorQ cmd;
  for (int i = 0; i < iiwa14::kNv; ++i) cmd(i) = 0.99 * iiwa14::kEffortLimit[static_cast<std::size_t>(i)] * (i % 2 ? 1 : -1);
  cmd *= 0.01;  // a moderate torque, then one at 99 % of every limit for a single tick
  for (int k = 0; k < 100; ++k) s.step(cmd);
  s.reset(kQ0, VectorQ::Zero());
  s.step(cmd * 100.0);
  EXPECT_FALSE(s.safety_stopped());
  EXPECT_EQ(s.safety().counters().episodes, 0u);
  EXPECT_EQ(s.safety().counters().violation_ticks, 0u);
}

TEST(SafetyMonitor, TorqueBeyondTheJointLimitStopsTheArmAtOnce) {
  RobotSim s = make(SafetyMode::Enforce);
  s.reset(kQ0, VectorQ::Zero());
  for (int k = 0; k < 10; ++k) s.step(VectorQ::Zero());
  VectorQ cmd = VectorQ::Zero();
  cmd(5) = iiwa14::kEffortLimit[5] + 0.5;  // A6: 40.5 N m > 40 N m
  s.step(cmd);
  ASSERT_TRUE(s.safety_stopped());
  const auto& c = s.safety().counters();
  EXPECT_EQ(c.stops, 1u);
  EXPECT_EQ(c.stop.kind, LimitKind::Torque);
  EXPECT_EQ(c.stop.joint, 5);
  EXPECT_EQ(c.stop.tick, 10);
  EXPECT_DOUBLE_EQ(c.stop.value, 40.5);
  EXPECT_DOUBLE_EQ(c.stop.limit, 40.0);
  EXPECT_EQ(c.by_kind[static_cast<std::size_t>(LimitKind::Torque)], 1u);
  // The violating command was not applied: the arm (at rest) was braked, i.e. held by g(q) alone.
  iiwa14::VectorQ g;
  iiwa14::gravity(kQ0, g);
  EXPECT_LT((s.measurement().tau_motor - g).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_LT((s.q() - kQ0).cwiseAbs().maxCoeff(), 1e-9);
}

TEST(SafetyMonitor, ANonFiniteTorqueIsATorqueViolation) {
  RobotSim s = make(SafetyMode::Enforce);
  s.reset(kQ0, VectorQ::Zero());
  VectorQ cmd = VectorQ::Zero();
  cmd(2) = NAN;
  EXPECT_EQ(s.step(cmd), sim::SimStatus::InvalidState);
  ASSERT_TRUE(s.safety_stopped());
  EXPECT_EQ(s.safety().counters().stop.kind, LimitKind::Torque);
  EXPECT_EQ(s.safety().counters().stop.joint, 2);
  EXPECT_TRUE(std::isnan(s.safety().counters().stop.value));
  EXPECT_TRUE(s.measurement().tau_motor.allFinite());
}

TEST(SafetyMonitor, VelocityBeyondTheLimitStopsAndTheArmBrakesToStandstill) {
  RobotSim s = make(SafetyMode::Enforce);
  VectorQ v0 = VectorQ::Zero();
  v0(3) = 0.9 * kVmax4;
  s.reset(kQ0, v0);
  VectorQ push = VectorQ::Zero();
  push(3) = 40.0;  // accelerates A4 past its 1.309 rad/s
  long k = 0;
  double v_before = s.v()(3);  // A4's velocity at the start of the tick that stopped the arm
  for (; k < 2000 && !s.safety_stopped(); ++k) {
    v_before = s.v()(3);
    s.step(push);
  }
  ASSERT_TRUE(s.safety_stopped()) << "A4 reached " << s.v()(3) << " rad/s";
  const auto& c = s.safety().counters();
  EXPECT_EQ(c.stop.kind, LimitKind::Velocity);
  EXPECT_EQ(c.stop.joint, 3);
  EXPECT_GT(c.stop.value, kVmax4);
  EXPECT_LE(v_before, kVmax4);  // found in the tick it crossed, not later
  EXPECT_DOUBLE_EQ(c.stop.limit, kVmax4);
  EXPECT_GT(c.stop.tick, 0);
  EXPECT_NEAR(c.stop.t, c.stop.tick * 1e-3, 1e-12);
  // The command keeps pushing; the stopped arm ignores it and brakes; the brakes then hold it.
  for (int n = 0; n < 1000 && !s.safety().brakes_closed(); ++n) s.step(push);
  ASSERT_TRUE(s.safety().brakes_closed()) << "still moving at " << s.v().transpose();
  EXPECT_GT(c.brakes_tick, c.stop_tick);
  const VectorQ held = s.q();
  for (int n = 0; n < 200; ++n) s.step(push);
  EXPECT_EQ(s.q(), held);
  EXPECT_EQ(s.v(), VectorQ::Zero());
  EXPECT_EQ(s.safety().counters().stops, 1u);  // latched: one stop
  s.reset(kQ0, VectorQ::Zero());             // reset() clears it (a new program run)
  EXPECT_FALSE(s.safety_stopped());
  s.step(VectorQ::Zero());
  EXPECT_FALSE(s.safety_stopped());
}

TEST(SafetyMonitor, PositionBeyondTheLimitStops) {
  RobotSim s = make(SafetyMode::Enforce);
  VectorQ q = kQ0, v = VectorQ::Zero();
  q(0) = iiwa14::kUpperPositionLimit[0] - 0.002;
  v(0) = 0.5 * iiwa14::kVelocityLimit[0];  // 0.74 rad/s towards the upper limit: crosses it in ~3 ms
  s.reset(q, v);
  for (int k = 0; k < 20 && !s.safety_stopped(); ++k) s.step(VectorQ::Zero());
  ASSERT_TRUE(s.safety_stopped());
  const auto& c = s.safety().counters();
  EXPECT_EQ(c.stop.kind, LimitKind::Position);
  EXPECT_EQ(c.stop.joint, 0);
  EXPECT_GT(c.stop.value, iiwa14::kUpperPositionLimit[0]);
  EXPECT_DOUBLE_EQ(c.stop.limit, iiwa14::kUpperPositionLimit[0]);
  for (int k = 0; k < 1000; ++k) s.step(VectorQ::Zero());
  EXPECT_TRUE(s.safety().brakes_closed());
  EXPECT_LT(s.q()(0) - iiwa14::kUpperPositionLimit[0], 0.02);  // braked within 2 cm (50 N m s/rad)

  // The lower limit too (A7: the widest range).
  q = kQ0;
  v = VectorQ::Zero();
  q(6) = iiwa14::kLowerPositionLimit[6] + 0.001;
  v(6) = -1.0;
  s.reset(q, v);
  for (int k = 0; k < 20 && !s.safety_stopped(); ++k) s.step(VectorQ::Zero());
  ASSERT_TRUE(s.safety_stopped());
  EXPECT_EQ(s.safety().counters().stop.joint, 6);
  EXPECT_DOUBLE_EQ(s.safety().counters().stop.limit, iiwa14::kLowerPositionLimit[6]);
}

TEST(SafetyMonitor, ObserveCountsEpisodesWithoutStopping) {
  RobotSim s = make(SafetyMode::Observe);
  s.reset(kQ0, VectorQ::Zero());
  VectorQ over = VectorQ::Zero();
  over(6) = 41.0;  // A7 beyond 40 N m
  s.step(VectorQ::Zero());
  s.step(over);  // episode 1 (tick 1) ...
  s.step(over);  // ... goes on
  s.step(VectorQ::Zero());
  s.step(over);  // episode 2 (tick 4)
  EXPECT_FALSE(s.safety_stopped());
  const auto& c = s.safety().counters();
  EXPECT_EQ(c.stops, 0u);
  EXPECT_EQ(c.episodes, 2u);
  EXPECT_EQ(c.by_kind[static_cast<std::size_t>(LimitKind::Torque)], 2u);
  EXPECT_EQ(c.violation_ticks, 3u);
  EXPECT_EQ(c.first.tick, 1);
  EXPECT_EQ(c.first.joint, 6);
  EXPECT_EQ(c.last.tick, 4);
  // The torque was applied (the motor saturates it at 40 N m): the arm was not stopped.
  EXPECT_GT(s.v()(6), 0.0);
}

TEST(SafetyMonitor, OffChecksNothing) {
  RobotSim s = make(SafetyMode::Off);
  s.reset(kQ0, VectorQ::Zero());
  s.step(VectorQ::Constant(1e4));
  EXPECT_FALSE(s.safety_stopped());
  EXPECT_EQ(s.safety().counters().episodes, 0u);
}

TEST(SafetyMonitor, StepsOfAStoppedArmDoNotAllocate) {
  RobotSim s = make(SafetyMode::Enforce);
  s.reset(kQ0, VectorQ::Constant(0.2));
  const auto n = testing_support::allocations_during([&] {
    s.step(VectorQ::Constant(1e3));  // stop
    for (int k = 0; k < 100; ++k) s.step(VectorQ::Constant(0.1));
  });
  EXPECT_TRUE(s.safety_stopped());
  EXPECT_EQ(n, 0u);
}

TEST(SafetyMonitor, ModesParseAndPrint) {
  SafetyMode m = SafetyMode::Off;
  EXPECT_TRUE(sim::parse_safety_mode("observe", m));
  EXPECT_EQ(m, SafetyMode::Observe);
  EXPECT_TRUE(sim::parse_safety_mode("enforce", m));
  EXPECT_EQ(m, SafetyMode::Enforce);
  EXPECT_FALSE(sim::parse_safety_mode("maybe", m));
  EXPECT_STREQ(sim::to_string(LimitKind::Velocity), "velocity");
  SimConfig bad;
  bad.safety.braking_damping = 0.0;
  EXPECT_NE(RobotSim::validate(bad).find("braking_damping"), std::string::npos);
}

}  // namespace
