// The command guard: each check and each limit trips (or clamps) on a crafted input, and whatever it
// sends respects every limit; the damped hold; the minimum hold; counters and the trip record.
#include <gtest/gtest.h>

#include <cmath>
#include <iiwa14/dynamics.hpp>
#include <solver/iiwa_robot.hpp>
#include <limits>

#include "../support/alloc_counter.hpp"
#include "safety/command_guard.hpp"

namespace {

using control::Command;
using safety::CommandGuard;
using safety::GuardConfig;
using safety::GuardReason;
using control::JointState;
using control::TickStatus;
using control::VectorQ;

const VectorQ kQ0 = (VectorQ() << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0).finished();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

VectorQ effort() {
  VectorQ e;
  for (int i = 0; i < 7; ++i) e(i) = iiwa14::kEffortLimit[static_cast<std::size_t>(i)];
  return e;
}

VectorQ gravity(const VectorQ& q) {
  VectorQ g;
  iiwa14::gravity(q, g);
  return g;
}

GuardConfig config(bool robot_adds_gravity, double rate = 1e9) {
  GuardConfig c;
  c.robot_adds_gravity = robot_adds_gravity;
  c.torque_rate_limit = rate;
  c.min_hold_cycles = 1;
  return c;
}

struct Guard {
  explicit Guard(const GuardConfig& c) : g(c, solver::iiwa14_limits(), solver::iiwa14_robot()) {}
  // One cycle as the control cycle runs it.
  const safety::GuardOutput& cycle(const JointState& x, const Command& cmd, TickStatus st = TickStatus::Ok) {
    const bool ok = g.check_measurement(x);
    return g.filter(x, ok ? st : TickStatus::Fallback, cmd);
  }
  CommandGuard g;
};

Command command(const VectorQ& q, const VectorQ& extra) {
  Command c;
  c.gravity = gravity(q);
  c.tau = c.gravity + extra;
  return c;
}

// Every sent torque: finite, |tau| <= L, and where the robot adds g, |tau - g| <= L too.
void expect_within_box(const safety::GuardOutput& o, const VectorQ& g, bool robot_adds_gravity, const VectorQ& L) {
  ASSERT_TRUE(o.sent.allFinite());
  ASSERT_TRUE(o.tau.allFinite());
  for (int i = 0; i < 7; ++i) {
    EXPECT_LE(std::abs(o.tau(i)), L(i) + 1e-9) << i;
    if (robot_adds_gravity) {
      EXPECT_LE(std::abs(o.sent(i)), L(i) + 1e-9) << i;
      EXPECT_NEAR(o.sent(i), o.tau(i) - g(i), 1e-9) << i;
    } else {
      EXPECT_EQ(o.sent(i), o.tau(i)) << i;
    }
  }
}

TEST(CommandGuard, PassesAGoodCommandUnchanged) {
  for (bool adds : {true, false}) {
    Guard G(config(adds));
    const JointState x{kQ0, VectorQ::Constant(0.1)};
    const Command c = command(kQ0, VectorQ::LinSpaced(-2.0, 2.0));
    const auto& o = G.cycle(x, c);
    EXPECT_FALSE(o.hold);
    EXPECT_FALSE(o.limited);
    EXPECT_LT((o.tau - c.tau).norm(), 1e-12);
    EXPECT_LT((o.sent - (adds ? VectorQ(c.tau - c.gravity) : c.tau)).norm(), 1e-12);
    EXPECT_EQ(G.g.counters().trips, 0u);
  }
}

TEST(CommandGuard, ClampsToTheEffortLimitsAndToTheTighterTaskLimit) {
  for (bool adds : {true, false}) {
    GuardConfig cfg = config(adds);
    Guard G(cfg);
    const JointState x{kQ0, VectorQ::Zero()};
    const auto& o = G.cycle(x, command(kQ0, VectorQ::Constant(1000.0)));
    EXPECT_TRUE(o.limited);
    EXPECT_FALSE(o.hold);
    expect_within_box(o, gravity(kQ0), adds, effort());
    for (int i = 0; i < 7; ++i) EXPECT_GT(o.tau(i), 0.5 * effort()(i)) << "clamped, not zeroed";
    EXPECT_EQ(G.g.counters().clamped_cycles, 1u);
    EXPECT_EQ(G.g.counters().trips, 0u);  // clamping is not a trip
  }
  GuardConfig tight = config(true);
  tight.torque_limit = VectorQ::Constant(30.0);
  Guard G(tight);
  const auto& o = G.cycle({kQ0, VectorQ::Zero()}, command(kQ0, VectorQ::Constant(-1000.0)));
  expect_within_box(o, gravity(kQ0), true, effort().cwiseMin(VectorQ::Constant(30.0)));
  EXPECT_LT((G.g.torque_limit() - effort().cwiseMin(VectorQ::Constant(30.0))).norm(), 1e-12);
}

TEST(CommandGuard, LimitsTheTorqueRate) {
  for (bool adds : {true, false}) {
    GuardConfig cfg = config(adds, 2e4);  // 20 N m per 1 ms cycle
    Guard G(cfg);
    const JointState x{kQ0, VectorQ::Zero()};
    VectorQ prev = G.cycle(x, command(kQ0, VectorQ::Zero())).sent;
    const Command jump = command(kQ0, VectorQ::Constant(75.0));
    int cycles = 0;
    for (; cycles < 10; ++cycles) {
      const auto& o = G.cycle(x, jump);
      for (int i = 0; i < 7; ++i) EXPECT_LE(std::abs(o.sent(i) - prev(i)), 20.0 + 1e-9) << i;
      expect_within_box(o, gravity(kQ0), adds, effort());
      prev = o.sent;
      if (!o.limited) break;
    }
    EXPECT_GE(cycles, 3);  // a 75 N m step (beyond the box on some joints) takes several cycles
    EXPECT_GT(G.g.counters().rate_limited_cycles, 2u);
  }
}

TEST(CommandGuard, NonFiniteMeasurementTripsAndHolds) {
  Guard G(config(true));
  JointState x{kQ0, VectorQ::Constant(0.3)};
  G.cycle(x, command(kQ0, VectorQ::Zero()));  // a good first cycle: the last usable position
  x.q(2) = kNaN;
  const auto& o = G.cycle(x, command(kQ0, VectorQ::Constant(5.0)));
  EXPECT_TRUE(o.hold);
  EXPECT_TRUE(o.sent.allFinite());
  EXPECT_LT((o.sent - (-5.0 * VectorQ::Constant(0.3))).norm(), 1e-12);  // -D v on the wire (FRI)
  const auto& c = G.g.counters();
  EXPECT_EQ(c.trips, 1u);
  EXPECT_EQ(c.trips_by_reason[static_cast<std::size_t>(GuardReason::MeasurementNonFinite)], 1u);
  EXPECT_EQ(c.first_trip.joint, 2);
  EXPECT_EQ(c.first_trip.cycle, 1u);
  EXPECT_TRUE(std::isnan(c.first_trip.value));
  // And a non-finite velocity: zero damping torque for that joint, never NaN.
  x.q = kQ0;
  x.v(4) = std::numeric_limits<double>::infinity();
  const auto& o2 = G.cycle(x, command(kQ0, VectorQ::Zero()));
  EXPECT_TRUE(o2.hold);
  EXPECT_TRUE(o2.sent.allFinite());
  EXPECT_EQ(o2.sent(4), 0.0);
}

TEST(CommandGuard, PositionBeyondTheLimitPlusMarginTrips) {
  Guard G(config(true));
  JointState x{kQ0, VectorQ::Zero()};
  x.q(1) = iiwa14::kUpperPositionLimit[1] + 0.049;  // inside the 0.05 rad margin
  EXPECT_TRUE(G.g.check_measurement(x));
  G.g.filter(x, TickStatus::Ok, command(x.q, VectorQ::Zero()));
  x.q(1) = iiwa14::kUpperPositionLimit[1] + 0.051;
  const auto& o = G.cycle(x, command(x.q, VectorQ::Constant(10.0)));
  EXPECT_TRUE(o.hold);
  EXPECT_EQ(G.g.counters().last_trip.reason, GuardReason::PositionOutOfRange);
  EXPECT_EQ(G.g.counters().last_trip.joint, 1);
  EXPECT_DOUBLE_EQ(G.g.counters().last_trip.value, x.q(1));
  x.q(1) = iiwa14::kLowerPositionLimit[1] - 0.06;
  EXPECT_FALSE(G.g.check_measurement(x));
}

TEST(CommandGuard, VelocityAboveTheFactorTimesTheLimitTrips) {
  Guard G(config(true));
  JointState x{kQ0, VectorQ::Zero()};
  x.v(6) = 1.49 * iiwa14::kVelocityLimit[6];
  EXPECT_TRUE(G.cycle(x, command(kQ0, VectorQ::Zero())).hold == false);
  x.v(6) = -1.51 * iiwa14::kVelocityLimit[6];
  const auto& o = G.cycle(x, command(kQ0, VectorQ::Zero()));
  EXPECT_TRUE(o.hold);
  EXPECT_EQ(G.g.counters().last_trip.reason, GuardReason::VelocityOutOfRange);
  EXPECT_EQ(G.g.counters().last_trip.joint, 6);
  // The hold brakes that joint: torque against its motion, within the limits.
  EXPECT_GT(o.sent(6), 0.0);
  expect_within_box(o, gravity(kQ0), true, effort());
}

TEST(CommandGuard, ControllerFallbackAndNonFiniteCommandsHold) {
  for (bool adds : {true, false}) {
    Guard G(config(adds));
    const JointState x{kQ0, VectorQ::Constant(-0.2)};
    const auto& o = G.cycle(x, command(kQ0, VectorQ::Zero()), TickStatus::Fallback);
    EXPECT_TRUE(o.hold);
    // The damped hold as a whole torque: g(q) - D v; on FRI the wire carries -D v.
    const VectorQ hold = (adds ? VectorQ::Zero() : gravity(kQ0)) + VectorQ::Constant(1.0);
    EXPECT_LT((o.sent - hold).norm(), 1e-9);
    Command bad = command(kQ0, VectorQ::Zero());
    bad.tau(5) = kNaN;
    const auto& o2 = G.cycle(x, bad);
    EXPECT_TRUE(o2.hold);
    EXPECT_TRUE(o2.sent.allFinite());
    const auto& c = G.g.counters();
    EXPECT_EQ(c.trips_by_reason[static_cast<std::size_t>(GuardReason::ControllerFallback)], 1u);
    EXPECT_EQ(c.trips_by_reason[static_cast<std::size_t>(GuardReason::CommandNonFinite)], 1u);
    EXPECT_EQ(c.last_trip.joint, 5);
    EXPECT_EQ(c.hold_cycles, 2u);
  }
}

TEST(CommandGuard, HoldsAtLeastTheMinimumNumberOfCycles) {
  GuardConfig cfg = config(true);
  cfg.min_hold_cycles = 10;
  Guard G(cfg);
  const JointState x{kQ0, VectorQ::Zero()};
  G.cycle(x, command(kQ0, VectorQ::Zero()), TickStatus::Fallback);
  int held = 1;
  while (G.cycle(x, command(kQ0, VectorQ::Constant(1.0))).hold) ++held;
  EXPECT_EQ(held, 10);
  EXPECT_EQ(G.g.counters().trips, 1u);
  EXPECT_EQ(G.g.counters().hold_cycles, 10u);
}

TEST(CommandGuard, InvalidConfigurationsAreNamed) {
  GuardConfig c;
  c.velocity_factor = 0.9;
  EXPECT_STREQ(safety::validate(c), "velocity_factor");
  c = GuardConfig{};
  c.torque_limit(3) = -1.0;
  EXPECT_STREQ(safety::validate(c), "torque_limit");
  c = GuardConfig{};
  c.torque_rate_limit = kNaN;
  EXPECT_STREQ(safety::validate(c), "torque_rate_limit");
  c = GuardConfig{};
  c.min_hold_cycles = 0;
  EXPECT_STREQ(safety::validate(c), "min_hold_cycles");
  EXPECT_THROW(CommandGuard(c, solver::iiwa14_limits(), solver::iiwa14_robot()), std::invalid_argument);
}

TEST(CommandGuard, CyclesDoNotAllocate) {
  Guard G(config(false, 2e4));
  JointState x{kQ0, VectorQ::Constant(0.1)};
  const auto n = testing_support::allocations_during([&] {
    for (int k = 0; k < 100; ++k) {
      x.q(0) = (k % 7 == 0) ? kNaN : kQ0(0);
      G.cycle(x, command(kQ0, VectorQ::Constant(k % 3 == 0 ? 500.0 : 1.0)), k % 5 ? TickStatus::Ok : TickStatus::Fallback);
    }
  });
  EXPECT_EQ(n, 0u);
}

}  // namespace
