// The TSID baseline on the simulated arm: it reaches a target, behaves on bad input, and its
// torque solves the QP it states (optimality of the normal equations, checked independently).
#include <gtest/gtest.h>

#include "../support/alloc_counter.hpp"
#include "control/tsid.hpp"
#include "iiwa14/dynamics.hpp"
#include "sim/robot_sim.hpp"
#include "solver/iiwa_robot.hpp"
#include "task/reach.hpp"

namespace {

using control::JointState;
using control::VectorQ;

const VectorQ kQ0 = (VectorQ() << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0).finished();
const Eigen::Vector3d kTarget(0.45, 0.15, 1.0);  // the reach task of the reference problems

std::shared_ptr<const task::Task> reach(const Eigen::Vector3d& target) {
  task::ReachParams p;
  p.target = target;
  return std::make_shared<const task::ReachTask>(p);
}

TEST(Tsid, ReachesTheTargetOnTheSimulatedArm) {
  control::TsidParams p;
  p.q_ref = kQ0;
  control::TsidController c(p, reach(kTarget), solver::iiwa14_robot());
  sim::RobotSim robot{sim::SimConfig{}};
  robot.reset(kQ0, VectorQ::Zero());
  ASSERT_TRUE(c.init({kQ0, VectorQ::Zero()}));
  VectorQ tau;
  for (int k = 0; k < 2000; ++k) {
    const auto& m = robot.measurement();
    ASSERT_EQ(c.tick(m.t, {m.q, m.v}, tau), control::TickStatus::Ok);
    robot.step(tau);
  }
  iiwa14::Placement ee;
  iiwa14::ee_placement(robot.q(), ee);
  EXPECT_LT((ee.translation - kTarget).norm(), 2e-3);  // the posture task pulls a little
  EXPECT_LT(robot.v().norm(), 1e-2);
}

TEST(Tsid, TorqueIsTheQpOptimum) {
  control::TsidParams p;
  p.q_ref = kQ0;
  control::TsidController c(p, reach(kTarget), solver::iiwa14_robot());
  const JointState x{kQ0 + VectorQ::Constant(0.05), VectorQ::LinSpaced(-0.3, 0.4)};
  VectorQ tau_cmd;
  ASSERT_EQ(c.tick(0.0, x, tau_cmd), control::TickStatus::Ok);
  // The QP's objective as a function of tau, evaluated directly; its gradient must vanish.
  const auto objective = [&](const VectorQ& tau) {
    iiwa14::VectorQ a, g;
    iiwa14::aba(x.q, x.v, tau, a);
    iiwa14::gravity(x.q, g);
    iiwa14::Placement oMee;
    iiwa14::Matrix6Q J;
    iiwa14::ee_jacobian(x.q, oMee, J);
    Eigen::Vector3d pdot;
    iiwa14::Matrix3Q dq, dv;
    iiwa14::ee_velocity_derivatives(x.q, x.v, pdot, dq, dv);
    const Eigen::Vector3d acc = J.topRows<3>() * a + dq * x.v;
    const Eigen::Vector3d a_task = p.kp_task * (kTarget - oMee.translation) - p.kd_task * pdot;
    const VectorQ a_post = p.kp_post * (p.q_ref - x.q) - p.kd_post * x.v;
    return 0.5 * p.w_task * (acc - a_task).squaredNorm() + 0.5 * p.w_post * (a - a_post).squaredNorm() +
           0.5 * p.w_tau * (tau - g).squaredNorm();
  };
  const VectorQ tau = c.last_torque();
  const double f0 = objective(tau);
  for (int i = 0; i < 7; ++i) {
    const double h = 1e-3;
    VectorQ e = VectorQ::Zero();
    e[i] = h;
    const double grad = (objective(tau + e) - objective(tau - e)) / (2 * h);
    EXPECT_NEAR(grad, 0.0, 1e-7) << "joint " << i;
    EXPECT_GT(objective(tau + e), f0);
  }
}

// A non-finite measurement: Fallback (the caller's guard holds), and the command stays finite (zero
// whole torque, zero gravity: nothing undefined even for a caller that ignores the status).
TEST(Tsid, NonFiniteMeasurementFallsBackWithAFiniteCommand) {
  control::TsidController c(control::TsidParams{}, reach(kTarget), solver::iiwa14_robot());
  VectorQ q = kQ0;
  q[3] = NAN;
  const VectorQ v = VectorQ::Constant(0.2);
  control::Command cmd;
  cmd.tau.setConstant(7.0);
  EXPECT_EQ(c.feedback(0.0, {q, v}, cmd), control::TickStatus::Fallback);
  EXPECT_TRUE(cmd.tau.isZero());
  EXPECT_TRUE(cmd.gravity.isZero());
  VectorQ vbad = v;
  vbad[0] = INFINITY;
  EXPECT_EQ(c.feedback(0.0, {kQ0, vbad}, cmd), control::TickStatus::Fallback);
  EXPECT_TRUE(cmd.tau.isZero());
  EXPECT_EQ(c.feedback(0.0, {kQ0, v}, cmd), control::TickStatus::Ok);
  VectorQ g;
  iiwa14::gravity(kQ0, g);
  EXPECT_LT((cmd.gravity - g).norm(), 1e-12);
  EXPECT_LT((cmd.tau - c.last_torque()).norm(), 1e-12);
}

TEST(Tsid, TickDoesNotAllocate) {
  control::TsidController c(control::TsidParams{}, reach(kTarget), solver::iiwa14_robot());
  VectorQ tau;
  const auto n = testing_support::allocations_during([&] {
    for (int k = 0; k < 100; ++k) c.tick(0.001 * k, {kQ0, VectorQ::Constant(0.1)}, tau);
  });
  EXPECT_EQ(n, 0u);
}

}  // namespace
