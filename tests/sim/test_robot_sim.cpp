// The simulated iiwa: physics (energy conservation of the true dynamics), the robot-side
// gravity compensation and saturation, the sensors, the delay, pushes, determinism, bad input.
// (Its safety controller: test_safety_monitor.cpp.)
#include <gtest/gtest.h>
#include <iiwa14/dynamics.hpp>

#include "../support/alloc_counter.hpp"
#include "sim/robot_sim.hpp"

namespace {

using sim::RobotSim;
using sim::SimConfig;
using sim::VectorQ;

const VectorQ kQ0 = (VectorQ() << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0).finished();

// Potential energy relative to q0: the line integral of g along the straight path (g = dU/dq),
// Simpson's rule on 200 intervals.
double potential(const VectorQ& q) {
  const int n = 200;
  double U = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double s = static_cast<double>(k) / n;
    VectorQ g;
    iiwa14::gravity(kQ0 + s * (q - kQ0), g);
    const double w = (k == 0 || k == n) ? 1.0 : (k % 2 ? 4.0 : 2.0);
    U += w * g.dot(q - kQ0);
  }
  return U / (3.0 * n);
}

double energy(const VectorQ& q, const VectorQ& v) {
  iiwa14::MatrixQ M;
  iiwa14::crba(q, M);
  return 0.5 * v.dot(M * v) + potential(q);
}

TEST(RobotSim, Rk4ConservesEnergyOfTheUnactuatedArm) {
  SimConfig c;
  c.gravity_compensation = false;  // nothing acts but gravity: a conservative system
  c.saturate = false;
  c.safety.mode = sim::SafetyMode::Off;  // the plant alone, without the robot's safety controller
  RobotSim s(c);
  const VectorQ v0 = VectorQ::Constant(0.5);
  ASSERT_EQ(s.reset(kQ0, v0), sim::SimStatus::Ok);
  const double e0 = energy(kQ0, v0);
  for (int k = 0; k < 500; ++k) ASSERT_EQ(s.step(VectorQ::Zero()), sim::SimStatus::Ok);
  EXPECT_GT((s.q() - kQ0).norm(), 0.1);  // it really moved
  EXPECT_NEAR(energy(s.q(), s.v()), e0, 1e-7 * std::max(1.0, std::fabs(e0)));
}

TEST(RobotSim, SemiImplicitEulerKeepsEnergyBounded) {
  SimConfig c;
  c.gravity_compensation = false;
  c.saturate = false;
  c.integrator = sim::Integrator::SemiImplicitEuler;
  c.safety.mode = sim::SafetyMode::Off;
  RobotSim s(c);
  s.reset(kQ0, VectorQ::Zero());
  // First order: the energy error is O(h) and does not grow (symplectic); compare with the
  // kinetic energy the fall reaches, and with RK4, which must be far more accurate.
  const double e0 = energy(kQ0, VectorQ::Zero());
  double peak_kinetic = 0.0;
  for (int k = 0; k < 500; ++k) {
    s.step(VectorQ::Zero());
    peak_kinetic = std::max(peak_kinetic, energy(s.q(), s.v()) - potential(s.q()));
  }
  EXPECT_GT(peak_kinetic, 1.0);
  EXPECT_NEAR(energy(s.q(), s.v()), e0, 0.02 * peak_kinetic);
}

TEST(RobotSim, GravityIsCompensatedInsideTheRobot) {
  RobotSim held{SimConfig{}};
  held.reset(kQ0, VectorQ::Zero());
  for (int k = 0; k < 1000; ++k) held.step(VectorQ::Zero());
  EXPECT_LT((held.q() - kQ0).cwiseAbs().maxCoeff(), 1e-9);
  iiwa14::VectorQ g;
  iiwa14::gravity(kQ0, g);
  EXPECT_LT((held.measurement().tau_motor - g).cwiseAbs().maxCoeff(), 1e-12);

  SimConfig off;
  off.gravity_compensation = false;
  off.safety.mode = sim::SafetyMode::Off;
  RobotSim falls(off);
  falls.reset(kQ0, VectorQ::Zero());
  for (int k = 0; k < 200; ++k) falls.step(VectorQ::Zero());
  EXPECT_GT((falls.q() - kQ0).norm(), 0.01);
}

TEST(RobotSim, MotorTorqueSaturatesAtEffortLimits) {
  SimConfig c;
  c.safety.mode = sim::SafetyMode::Off;  // the motors' own saturation (the safety stop is tested in test_safety_monitor)
  RobotSim s{c};
  s.reset(kQ0, VectorQ::Zero());
  s.step(VectorQ::Constant(1e4));
  for (int i = 0; i < iiwa14::kNv; ++i) EXPECT_DOUBLE_EQ(s.measurement().tau_motor[i], iiwa14::kEffortLimit[static_cast<size_t>(i)]);
  s.step(VectorQ::Constant(-1e4));
  for (int i = 0; i < iiwa14::kNv; ++i) EXPECT_DOUBLE_EQ(s.measurement().tau_motor[i], -iiwa14::kEffortLimit[static_cast<size_t>(i)]);
}

TEST(RobotSim, OneTickCommandDelay) {
  SimConfig c;
  c.command_delay_ticks = 1;
  RobotSim s(c);
  s.reset(kQ0, VectorQ::Zero());
  iiwa14::VectorQ g;
  iiwa14::gravity(kQ0, g);
  const VectorQ cmd = VectorQ::Constant(1.0);
  s.step(cmd);
  EXPECT_LT((s.measurement().tau_motor - g).cwiseAbs().maxCoeff(), 1e-12);  // not yet applied
  const VectorQ q1 = s.q();
  s.step(VectorQ::Zero());
  iiwa14::gravity(q1, g);
  EXPECT_LT((s.measurement().tau_motor - (g + cmd)).cwiseAbs().maxCoeff(), 1e-12);  // one tick late
}

TEST(RobotSim, SensorsAreDeterministicForASeed) {
  SimConfig c;
  c.position_noise = 1e-4;
  c.velocity_noise = 1e-3;
  c.seed = 42;
  RobotSim a(c), b(c);
  c.seed = 43;
  RobotSim other(c);
  for (auto* s : {&a, &b, &other}) s->reset(kQ0, VectorQ::Constant(0.1));
  bool differs = false;
  for (int k = 0; k < 50; ++k) {
    const VectorQ u = VectorQ::Constant(std::sin(0.1 * k));
    a.step(u);
    b.step(u);
    other.step(u);
    EXPECT_EQ(a.measurement().q, b.measurement().q);
    EXPECT_EQ(a.measurement().v, b.measurement().v);
    differs |= (a.measurement().q - other.measurement().q).norm() > 0.0;
  }
  EXPECT_TRUE(differs);
  // the noise has about the configured size
  EXPECT_LT((a.measurement().q - a.q()).cwiseAbs().maxCoeff(), 6e-4);
  EXPECT_GT((a.measurement().q - a.q()).cwiseAbs().maxCoeff(), 1e-6);
}

TEST(RobotSim, EncoderQuantisation) {
  SimConfig c;
  c.encoder_resolution = 1e-3;
  RobotSim s(c);
  s.reset(kQ0, VectorQ::Constant(0.3));
  for (int k = 0; k < 20; ++k) s.step(VectorQ::Zero());
  for (int i = 0; i < iiwa14::kNv; ++i) {
    const double steps = s.measurement().q[i] / 1e-3;
    EXPECT_NEAR(steps, std::round(steps), 1e-6);
    EXPECT_LE(std::fabs(s.measurement().q[i] - s.q()[i]), 0.5e-3 + 1e-12);
  }
}

TEST(RobotSim, PushDisplacesTheEndEffector) {
  RobotSim calm{SimConfig{}}, pushed{SimConfig{}};
  calm.reset(kQ0, VectorQ::Zero());
  pushed.reset(kQ0, VectorQ::Zero());
  pushed.set_push({0.05, 0.2, Eigen::Vector3d(30.0, 0.0, 0.0)});
  for (int k = 0; k < 300; ++k) {
    calm.step(VectorQ::Zero());
    pushed.step(VectorQ::Zero());
  }
  iiwa14::Placement a, b;
  iiwa14::ee_placement(calm.q(), a);
  iiwa14::ee_placement(pushed.q(), b);
  EXPECT_GT(b.translation.x() - a.translation.x(), 0.01);
}

TEST(RobotSim, BadInputIsRejectedOrHeld) {
  SimConfig bad;
  bad.substeps = 0;
  EXPECT_NE(RobotSim::validate(bad).find("substeps"), std::string::npos);
  EXPECT_THROW(RobotSim{bad}, std::invalid_argument);
  bad = SimConfig{};
  bad.control_dt = -1.0;
  EXPECT_NE(RobotSim::validate(bad).find("control_dt"), std::string::npos);

  RobotSim s{SimConfig{}};
  VectorQ nan_q = kQ0;
  nan_q[2] = NAN;
  EXPECT_EQ(s.reset(nan_q, VectorQ::Zero()), sim::SimStatus::InvalidState);
  ASSERT_EQ(s.reset(kQ0, VectorQ::Constant(0.5)), sim::SimStatus::Ok);
  VectorQ cmd = VectorQ::Zero();
  cmd[0] = NAN;
  EXPECT_EQ(s.step(cmd), sim::SimStatus::InvalidState);
  EXPECT_TRUE(s.q().allFinite());
  EXPECT_TRUE(s.measurement().tau_motor.allFinite());
  const double speed = s.v().norm();
  for (int k = 0; k < 500; ++k) s.step(cmd);  // the damped hold slows the arm down
  EXPECT_LT(s.v().norm(), 0.5 * speed);
}

TEST(RobotSim, StepDoesNotAllocate) {
  SimConfig c;
  c.position_noise = 1e-4;
  c.velocity_noise = 1e-3;
  c.command_delay_ticks = 1;
  RobotSim s(c);
  s.reset(kQ0, VectorQ::Zero());
  s.set_push({0.0, 1.0, Eigen::Vector3d(1, 2, 3)});
  const auto n = testing_support::allocations_during([&] {
    for (int k = 0; k < 100; ++k) s.step(VectorQ::Constant(0.1));
  });
  EXPECT_EQ(n, 0u);
}

}  // namespace
