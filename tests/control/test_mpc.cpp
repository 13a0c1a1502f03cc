// The MPC controllers and the fractional warm-start shift: what a tick computes, allocation-free
// ticks, the damped-hold fallback on bad input and the recovery after it.
#include <gtest/gtest.h>

#include <cmath>
#include <iiwa14/dynamics.hpp>
#include <solver/iiwa_robot.hpp>
#include <solver/node.hpp>

#include "../support/alloc_counter.hpp"
#include "control/mpc.hpp"
#include "control/task_costs.hpp"
#include "control/task_config.hpp"

namespace {

using control::JointState;
using control::MpcController;
using control::MpcParams;
using control::VectorQ;
using solver::VectorX;

MpcParams params(MpcParams::Mode mode) {
  MpcParams p = control::load_task_config(IIWA_DEFAULT_TASK).mpc;
  p.mode = mode;
  return p;
}

JointState start() { return control::load_task_config(IIWA_DEFAULT_TASK).initial; }

// The task of the default task file (robot/tasks/pick_place.yaml).
std::shared_ptr<const task::Task> pick_place() { return control::load_task_config(IIWA_DEFAULT_TASK).task; }

// The closed-loop tick: the command is the plan's first control at the measured state, and the
// preparation after it steps from that state. Checked against the arm's own dynamics (iiwa14::aba,
// verified against Pinocchio), not against the controller's formula: driving the arm from the
// measurement with the whole torque over one node (Euler, as the OCP discretises) gives the next node
// f(x^, u0), and the prepared trajectory's first node is x^ moved dt / delta toward it. The command's
// torque is the solver's policy at x^ and its gravity g(q_g) one control period ahead (mpc.hpp), both
// recomputed from the solver's trajectory and gains read before prepare() and from iiwa14::gravity; the
// robot, adding its own g(q), applies the commanded torque to within the change of gravity over 1 ms.
TEST(Mpc, ClosedLoopCommandsThePlansFirstControlFromTheMeasurement) {
  const MpcParams p = params(MpcParams::Mode::ClosedLoop);
  MpcController c(p, solver::iiwa14_robot(), pick_place());
  const JointState x0 = start();
  ASSERT_TRUE(c.init(x0));
  JointState x = x0;
  x.v(1) = 0.05;  // a measured state away from the prediction
  const auto& s = c.solver();
  // The prepared trajectory and policy the feedback uses, read from the solver before prepare() moves them.
  ASSERT_TRUE(s.direction_ready());
  const VectorX plan_x0 = s.xs()[0], plan_x1 = s.xs()[1];
  VectorX x_hat;
  x_hat << x.q, x.v;
  // u*_0 = u_0 - k_0 - K_0 (x^ - x_0): fddp.hpp's policy at the measurement.
  const solver::VectorU u_expected = s.us()[0] - s.feedforward(0) - s.feedback(0) * (x_hat - plan_x0);
  control::Command cmd;
  ASSERT_EQ(c.feedback(1e-3, x, cmd), control::TickStatus::Ok);
  EXPECT_LT((c.last_tick().tau - c.last_tick().u0).norm(), 1e-12);
  EXPECT_LT((cmd.tau - u_expected).norm(), 1e-9) << "cmd.tau " << cmd.tau.transpose() << "\nu*_0  "
                                                  << u_expected.transpose();
  // GravityAt::Predicted (mpc.hpp): g(q_g), q_g = q^ + control_dt (v^ + v_1 - v_0), v_0, v_1 the plan's
  // first two nodes' velocities; g from the generated dynamics (verified against Pinocchio).
  const VectorQ q_g = x.q + p.control_dt * (x.v + plan_x1.tail<7>() - plan_x0.tail<7>());
  VectorQ g_expected, g_measured;
  iiwa14::gravity(q_g, g_expected);
  iiwa14::gravity(x.q, g_measured);
  EXPECT_LT((cmd.gravity - g_expected).norm(), 1e-12) << "cmd.gravity " << cmd.gravity.transpose()
                                                      << "\ng(q_g)      " << g_expected.transpose();
  // Physically: 1 ms ahead of the measurement, so close to g(q^) (N m) but not at it.
  EXPECT_LT((cmd.gravity - g_measured).norm(), 0.05) << "g(q_g) - g(q^) " << (cmd.gravity - g_measured).transpose();
  EXPECT_GT((cmd.gravity - g_measured).norm(), 1e-6) << "gravity at the measured q, not the predicted one";
  c.prepare();
  VectorQ a;
  iiwa14::aba(x.q, x.v, cmd.tau, a);
  const VectorQ v1 = x.v + p.node_dt * a;
  const VectorQ q1 = x.q + p.node_dt * v1;
  VectorX xm, x1;
  xm << x.q, x.v;
  x1 << q1, v1;
  const double phi = p.control_dt / p.node_dt;
  EXPECT_LT((s.xs()[0] - ((1.0 - phi) * xm + phi * x1)).norm(), 1e-9);
  EXPECT_EQ(s.problem().x0, s.xs()[0]);
  EXPECT_EQ(c.last_tick().solver_status, solver::Status::Ok);
  EXPECT_TRUE(s.direction_ready());
}

// The open-loop tick starts from the prepared prediction x1* (not the measurement) and adds the PD.
TEST(Mpc, OpenLoopStartsFromThePredictionAndAddsThePd) {
  MpcParams p = params(MpcParams::Mode::OpenLoop);
  MpcController c(p, solver::iiwa14_robot(), pick_place());
  const JointState x0 = start();
  ASSERT_TRUE(c.init(x0));
  VectorQ tau;
  ASSERT_EQ(c.tick(0.0, x0, tau), control::TickStatus::Ok);
  // The preparation left the prediction x1* as the OCP's x0 and the trajectory's first node.
  const VectorX x1 = c.solver().xs()[0];
  EXPECT_EQ(c.solver().problem().x0, x1);
  const solver::VectorU u_expected = c.solver().us()[0] - c.solver().feedforward(0);  // x_s = x_0
  JointState x = x0;
  x.q(0) += 0.01;
  control::Command cmd;
  ASSERT_EQ(c.feedback(1e-3, x, cmd), control::TickStatus::Ok);
  EXPECT_EQ(c.last_tick().x1_pred, x1);
  EXPECT_LT((c.last_tick().u0 - u_expected).norm(), 1e-12);
  const VectorQ pd = p.kp.cwiseProduct(x1.head<7>() - x.q) + p.kd.cwiseProduct(x1.tail<7>() - x.v);
  EXPECT_LT((c.last_tick().tau - (c.last_tick().u0 + pd)).norm(), 1e-9);
  EXPECT_LT(pd(0), -1.0);  // pushes joint 1 back toward the plan
  c.prepare();
  EXPECT_EQ(c.last_tick().solver_status, solver::Status::Ok);
}

TEST(Mpc, GravityAtTheMeasuredConfigurationOption) {
  MpcParams p = params(MpcParams::Mode::ClosedLoop);
  p.gravity_at = MpcParams::GravityAt::Measured;
  MpcController c(p, solver::iiwa14_robot(), pick_place());
  const JointState x0 = start();
  ASSERT_TRUE(c.init(x0));
  VectorQ tau, g;
  ASSERT_EQ(c.tick(0.0, x0, tau), control::TickStatus::Ok);
  iiwa14::gravity(x0.q, g);
  EXPECT_LT((tau - (c.last_tick().u0 - g)).norm(), 1e-12);
}

TEST(Mpc, TicksDoNotAllocate) {
  for (auto mode : {MpcParams::Mode::ClosedLoop, MpcParams::Mode::OpenLoop}) {
    MpcController c(params(mode), solver::iiwa14_robot(), pick_place());
    const JointState x0 = start();
    ASSERT_TRUE(c.init(x0));
    VectorQ tau;
    JointState x = x0;
    int ok = 0;
    control::TickStatus bad_status = control::TickStatus::Ok, after = control::TickStatus::Fallback;
    const auto n = testing_support::allocations_during([&] {
      for (int k = 0; k < 50; ++k) {
        x.q(0) = x0.q(0) + 1e-4 * k;
        ok += c.tick(1e-3 * k, x, tau) == control::TickStatus::Ok;
      }
      JointState bad = x0;
      bad.v(2) = std::nan("");
      bad_status = c.tick(0.051, bad, tau);
      after = c.tick(0.052, x0, tau);
    });
    EXPECT_EQ(n, 0u) << c.name();
    EXPECT_EQ(ok, 50) << c.name();  // the ticks measured are real MPC ticks, not fallbacks
    EXPECT_EQ(bad_status, control::TickStatus::Fallback);
    EXPECT_EQ(after, control::TickStatus::Ok);
  }
}

// A non-finite measurement: Fallback with a finite command (zero whole torque and gravity; the
// caller's guard sends the damped hold, tests/control/test_command_guard.cpp), then recovery.
TEST(Mpc, NonFiniteMeasurementFallsBackThenRecovers) {
  MpcParams p = params(MpcParams::Mode::ClosedLoop);
  MpcController c(p, solver::iiwa14_robot(), pick_place());
  const JointState x0 = start();
  ASSERT_TRUE(c.init(x0));
  VectorQ tau;
  JointState bad = x0;
  bad.q(3) = std::numeric_limits<double>::infinity();
  bad.v.setConstant(0.2);
  control::Command cmd;
  cmd.tau.setConstant(3.0);
  EXPECT_EQ(c.feedback(0.0, bad, cmd), control::TickStatus::Fallback);
  EXPECT_TRUE(cmd.tau.isZero());
  EXPECT_TRUE(cmd.gravity.isZero());
  EXPECT_EQ(c.last_tick().solver_status, solver::Status::InvalidInput);
  bad.v(0) = std::nan("");
  EXPECT_EQ(c.tick(1e-3, bad, tau), control::TickStatus::Fallback);
  EXPECT_TRUE(tau.isZero());
  // A good measurement: a fresh solve from the quasi-static guess, finite torque again.
  EXPECT_EQ(c.tick(2e-3, x0, tau), control::TickStatus::Ok);
  EXPECT_TRUE(tau.allFinite());
  EXPECT_EQ(c.tick(3e-3, x0, tau), control::TickStatus::Ok);
  EXPECT_LT(tau.norm(), 50.0);
}

TEST(Mpc, NonFiniteTimeIsRejected) {
  MpcController c(params(MpcParams::Mode::ClosedLoop), solver::iiwa14_robot(), pick_place());
  ASSERT_TRUE(c.init(start()));
  VectorQ tau;
  EXPECT_EQ(c.tick(std::nan(""), start(), tau), control::TickStatus::Fallback);
  EXPECT_TRUE(tau.allFinite());
}

TEST(Mpc, InvalidParametersAreNamed) {
  MpcParams p = params(MpcParams::Mode::ClosedLoop);
  p.horizon = 0;
  EXPECT_STREQ(control::validate(p), "horizon");
  EXPECT_THROW((MpcController{p, solver::iiwa14_robot(), pick_place()}), std::invalid_argument);
  p = params(MpcParams::Mode::ClosedLoop);
  p.control_dt = 0.1;
  EXPECT_STREQ(control::validate(p), "control_dt");
  p = params(MpcParams::Mode::ClosedLoop);
  p.kd(2) = -1.0;
  EXPECT_STREQ(control::validate(p), "kd");
  // without a task (the task's own parameters are the task's: tests/task)
  EXPECT_THROW((MpcController{params(MpcParams::Mode::ClosedLoop), solver::iiwa14_robot(), nullptr}),
               std::invalid_argument);
}

// --- The fractional shift of the solver's warm start ---------------------------------------------

struct ShiftFixture : ::testing::Test {
  std::unique_ptr<solver::FddpSolver> solver;
  void SetUp() override {
    MpcParams p = params(MpcParams::Mode::ClosedLoop);
    MpcController c(p, solver::iiwa14_robot(), pick_place());
    solver = std::make_unique<solver::FddpSolver>(solver::iiwa14_robot());
    // A moving trajectory: the pick-and-place OCP at t = 0.7 s, solved from a state with velocity.
    solver::OcpProblem ocp;
    ocp.N = p.horizon;
    ocp.dt = p.node_dt;
    ocp.x0 << start().q, VectorQ::Constant(0.1);
    ocp.set_costs(control::mpc_running_costs(p), control::mpc_running_costs(p));
    ocp.terminal().control_weight = 0.0;
    ASSERT_EQ(solver->init(ocp), solver::Status::Ok);
    ASSERT_EQ(control::set_task_costs(*solver, *pick_place(), 0.7), solver::Status::Ok);
    solver->solve(3);
  }
};

TEST_F(ShiftFixture, InterpolatesStatesAndControlsAndHoldsTheEnd) {
  const int N = solver->horizon();
  std::vector<VectorX> xs(solver->xs().begin(), solver->xs().end());
  std::vector<solver::VectorU> us(solver->us().begin(), solver->us().end());
  const double phi = 0.3;
  ASSERT_EQ(solver->shift_warm_start(phi, true), solver::Status::Ok);
  for (int k = 0; k < N; ++k)
    EXPECT_LT((solver->xs()[k] - ((1 - phi) * xs[k] + phi * xs[k + 1])).norm(), 1e-14) << k;
  EXPECT_EQ(solver->xs()[N], xs[N]);
  for (int k = 0; k + 1 < N; ++k)
    EXPECT_LT((solver->us()[k] - ((1 - phi) * us[k] + phi * us[k + 1])).norm(), 1e-12) << k;
  EXPECT_EQ(solver->us()[N - 1], us[N - 1]);
  EXPECT_EQ(solver->shift_warm_start(-0.1, true), solver::Status::InvalidInput);
  EXPECT_EQ(solver->shift_warm_start(std::nan(""), true), solver::Status::InvalidInput);
}

TEST_F(ShiftFixture, ZeroShiftKeepsTheTrajectory) {
  std::vector<VectorX> xs(solver->xs().begin(), solver->xs().end());
  ASSERT_EQ(solver->shift_warm_start(0.0, true), solver::Status::Ok);
  for (int k = 0; k <= solver->horizon(); ++k) EXPECT_EQ(solver->xs()[k], xs[k]);
}

// The interpolated linearisation is a first-order approximation: one iteration from it lands close to
// the iteration from the exact linearisation (same shifted trajectory, same x0).
TEST_F(ShiftFixture, InterpolatedLinearisationStepsLikeTheExactOne) {
  solver::FddpSolver exact(solver::iiwa14_robot());
  ASSERT_EQ(exact.init(solver->problem()), solver::Status::Ok);
  const double phi = 1.0 / 30.0;
  std::vector<VectorX> xs(solver->xs().begin(), solver->xs().end());
  std::vector<solver::VectorU> us(solver->us().begin(), solver->us().end());
  ASSERT_EQ(solver->shift_warm_start(phi, true), solver::Status::Ok);
  std::vector<VectorX> xs_shift(solver->xs().begin(), solver->xs().end());
  std::vector<solver::VectorU> us_shift(solver->us().begin(), solver->us().end());
  VectorX x0 = xs_shift[0];
  x0(7) += 0.02;  // the measurement moved
  solver->set_x0(x0);
  ASSERT_EQ(exact.set_x0(x0), solver::Status::Ok);
  solver->solve(1);
  exact.solve(xs_shift, us_shift, false, 1);
  double du = 0.0, u_scale = 0.0;
  for (int k = 0; k < solver->horizon(); ++k) {
    du = std::max(du, (solver->us()[k] - exact.us()[k]).norm());
    u_scale = std::max(u_scale, (exact.us()[k] - us_shift[k]).norm());
  }
  EXPECT_GT(u_scale, 0.0);
  EXPECT_LT(du, 0.05 * u_scale + 1e-3) << "step difference " << du << " vs step size " << u_scale;
  EXPECT_NEAR(solver->info().cost, exact.info().cost, 1e-3 * exact.info().cost);
}

}  // namespace
