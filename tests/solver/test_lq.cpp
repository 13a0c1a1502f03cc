// FDDP on an LQ problem: one step reaches the Riccati / KKT solution; box-FDDP respects bounds and is
// optimal (projected gradient), and equals FDDP when the bounds are inactive.
#include <gtest/gtest.h>

#include "../support/alloc_counter.hpp"
#include "lq_fixture.hpp"

using namespace solver;
using namespace lqtest;

namespace {

template <class V>
double max_diff(std::span<const V> a, const std::vector<V>& b) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, (a[i] - b[i]).template lpNorm<Eigen::Infinity>());
  return m;
}

}  // namespace

// One FDDP step on the LQ problem of an Nq-joint LinearRobot reaches the dense KKT solution.
template <int Nq>
void expect_one_step_reaches_kkt(bool gravity_q) {
  using VectorX = generic::VectorX<Nq>;
  using VectorU = generic::VectorU<Nq>;
  const generic::LinearRobot<Nq> robot = make_robot<Nq>();
  const auto pr = make_problem<Nq>(12, gravity_q);
  const auto ref = solve_dense(robot, *pr);
  // the reference is not trivial
  ASSERT_GT(max_diff(std::span<const VectorU>(ref.us), std::vector<VectorU>(ref.us.size(), VectorU::Zero())), 0.1);

  // Crocoddyl's default regularisation (1e-9 on Quu and Vxx) perturbs the Riccati solution by
  // ~mu / Quu ~ 1e-6 relative (Quu ~ dt * 0.01 here); without it the step is exact.
  SolverOptions opt;
  opt.reg_min = 1e-16;
  generic::FddpSolver<Nq> solver(robot);
  ASSERT_EQ(solver.init(*pr, opt), Status::Ok);
  // infeasible warm start far from the solution
  std::vector<VectorX> xs(13, VectorX::Constant(0.7));
  std::vector<VectorU> us(12, VectorU::Constant(-3.0));
  EXPECT_EQ(solver.solve(xs, us, false, 1), Status::MaxIterations);
  EXPECT_EQ(solver.info().steplength, 1.0);
  EXPECT_LT(max_diff(solver.xs(), ref.xs), 1e-7);
  EXPECT_LT(max_diff(solver.us(), ref.us), 1e-7);
  EXPECT_GT(solver.gap(5).norm(), 0.1);  // the start had gaps, the full step closed them
  EXPECT_TRUE(solver.info().is_feasible);

  // Full solve: the second backward pass finds a zero step; Crocoddyl counts iterations = 1.
  EXPECT_EQ(solver.solve(xs, us, false), Status::Converged);
  EXPECT_EQ(solver.info().iterations, 1);
  EXPECT_LT(solver.info().stop, 1e-12);
  EXPECT_LT(max_diff(solver.xs(), ref.xs), 1e-7);
  for (int k = 0; k < 12; ++k) EXPECT_LT(solver.feedforward(k).norm(), 1e-6);
  const double J = trajectory_cost(robot, *pr, solver.xs(), solver.us());
  EXPECT_NEAR(solver.info().cost, J, 1e-12 * std::abs(J));

  // Default regularisation: still one iteration, within the regularisation's perturbation.
  ASSERT_EQ(solver.set_options(SolverOptions{}), Status::Ok);
  EXPECT_EQ(solver.solve(xs, us, false), Status::Converged);
  EXPECT_EQ(solver.info().iterations, 1);
  EXPECT_LT(max_diff(solver.us(), ref.us), 1e-4);
  EXPECT_LT(max_diff(solver.xs(), ref.xs), 1e-5);
}

class Lq : public ::testing::TestWithParam<bool> {};

TEST_P(Lq, OneStepReachesTheKktSolution) { expect_one_step_reaches_kkt<7>(GetParam()); }
TEST_P(Lq, OneStepReachesTheKktSolutionWithSixJoints) { expect_one_step_reaches_kkt<6>(GetParam()); }
INSTANTIATE_TEST_SUITE_P(ControlReference, Lq, ::testing::Values(true, false));

TEST(LqPolicy, FeedbackGainPredictsTheOptimalResponse) {
  // For an LQ problem the Riccati gain is exact: the optimum from a perturbed x0 differs from the
  // nominal one by du_0 = -K_0 dx0.
  const LinearRobot robot = make_robot();
  auto pr = make_problem(10);
  FddpSolver solver(robot);
  ASSERT_EQ(solver.init(*pr), Status::Ok);
  ASSERT_EQ(solver.solve(), Status::Converged);
  const MatrixUX K0 = solver.feedback(0);
  const VectorU u0 = solver.us()[0];
  VectorX dx = VectorX::Zero();
  dx(2) = 0.05;
  dx(9) = -0.1;
  pr->x0 += dx;
  const auto ref = solve_dense(robot, *pr);
  EXPECT_LT((ref.us[0] - (u0 - K0 * dx)).norm(), 1e-6);
  EXPECT_GT((ref.us[0] - u0).norm(), 1e-3);
}

TEST(BoxLq, RespectsBoundsAndIsOptimal) {
  const LinearRobot robot = make_robot();
  auto pr = make_problem(10);
  FddpSolver free_solver(robot);
  ASSERT_EQ(free_solver.init(*pr), Status::Ok);
  ASSERT_EQ(free_solver.solve(), Status::Converged);
  // Bounds that cut the unconstrained controls.
  VectorU umin = VectorU::Constant(1e9), umax = VectorU::Constant(-1e9);
  for (const VectorU& u : free_solver.us()) {
    umin = umin.cwiseMin(u);
    umax = umax.cwiseMax(u);
  }
  pr->has_torque_limits = true;
  pr->u_lower = umin + 0.3 * (umax - umin);
  pr->u_upper = umax - 0.3 * (umax - umin);
  SolverOptions opt;
  opt.stop_threshold = 1e-12;
  FddpSolver solver(robot);
  ASSERT_EQ(solver.init(*pr, opt), Status::Ok);
  const Status s = solver.solve();
  EXPECT_TRUE(s == Status::Converged || s == Status::MaxIterations) << to_string(s);
  int at_bound = 0;
  for (const VectorU& u : solver.us()) {
    for (int i = 0; i < kNu; ++i) {
      EXPECT_GE(u(i), pr->u_lower(i));
      EXPECT_LE(u(i), pr->u_upper(i));
      at_bound += (u(i) == pr->u_lower(i) || u(i) == pr->u_upper(i)) ? 1 : 0;
    }
  }
  EXPECT_GT(at_bound, 5);
  // Single-shooting optimality: dJ/du_k,i = 0 on free controls, >= 0 at the lower, <= 0 at the upper bound.
  auto rollout_cost = [&](std::vector<VectorU> us) {
    std::vector<VectorX> xs(static_cast<std::size_t>(pr->N + 1));
    xs[0] = pr->x0;
    for (int k = 0; k < pr->N; ++k) {
      VectorX xn;
      running_calc(robot, pr->node(k), pr->dt, xs[static_cast<std::size_t>(k)], us[static_cast<std::size_t>(k)], xn);
      xs[static_cast<std::size_t>(k + 1)] = xn;
    }
    return trajectory_cost(robot, *pr, xs, us);
  };
  std::vector<VectorU> us(solver.us().begin(), solver.us().end());
  const double h = 1e-6;
  for (int k = 0; k < pr->N; ++k) {
    for (int i = 0; i < kNu; ++i) {
      auto up = us, dn = us;
      up[static_cast<std::size_t>(k)](i) += h;
      dn[static_cast<std::size_t>(k)](i) -= h;
      const double gki = (rollout_cost(up) - rollout_cost(dn)) / (2 * h);
      const double u = us[static_cast<std::size_t>(k)](i);
      if (u == pr->u_lower(i)) {
        EXPECT_GE(gki, -1e-5) << k << "," << i;
      } else if (u == pr->u_upper(i)) {
        EXPECT_LE(gki, 1e-5) << k << "," << i;
      } else {
        EXPECT_NEAR(gki, 0.0, 1e-5) << k << "," << i;
      }
    }
  }
}

TEST(BoxLq, InactiveBoundsMatchTheUnconstrainedSolve) {
  const LinearRobot robot = make_robot();
  auto pr = make_problem(10);
  FddpSolver a(robot), b(robot);
  ASSERT_EQ(a.init(*pr), Status::Ok);
  pr->has_torque_limits = true;
  pr->u_lower.setConstant(-1e4);
  pr->u_upper.setConstant(1e4);
  ASSERT_EQ(b.init(*pr), Status::Ok);
  ASSERT_EQ(a.solve(), Status::Converged);
  ASSERT_EQ(b.solve(), Status::Converged);
  EXPECT_EQ(a.info().iterations, b.info().iterations);
  for (int k = 0; k < pr->N; ++k) EXPECT_LT((a.us()[static_cast<std::size_t>(k)] - b.us()[static_cast<std::size_t>(k)]).norm(), 1e-9);
  EXPECT_NEAR(a.info().cost, b.info().cost, 1e-12);
}

// The mock's inertia and nonlinear effects are those of its dynamics: a = M^-1 (tau - nle).
TEST(LinearRobotModel, MassMatrixAndNonlinearEffectsGiveItsDynamics) {
  const LinearRobot robot = make_robot();
  VectorQ q, v, tau;
  q << 0.3, -0.2, 0.1, 0.5, -0.4, 0.2, 0.7;
  v << -0.1, 0.2, 0.3, -0.4, 0.5, -0.6, 0.7;
  tau << 1, -2, 3, -4, 5, -6, 7;
  VectorQ a, h;
  MatrixQ M;
  robot.forward_dynamics(q, v, tau, a);
  robot.mass_matrix(q, M);
  robot.nonlinear_effects(q, v, h);
  EXPECT_LT((M.partialPivLu().solve(tau - h) - a).lpNorm<Eigen::Infinity>(), 1e-12);
}
