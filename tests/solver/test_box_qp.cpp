// Box-QP: unconstrained solution, KKT conditions of constrained solutions, the free-block inverse.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <random>

#include "solver/box_qp.hpp"

using namespace solver;

namespace {

MatrixU random_spd(std::mt19937& rng) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  MatrixU A;
  for (int i = 0; i < kNu; ++i)
    for (int j = 0; j < kNu; ++j) A(i, j) = d(rng);
  return A * A.transpose() + 0.5 * MatrixU::Identity();
}

VectorU random_vec(std::mt19937& rng, double s) {
  std::uniform_real_distribution<double> d(-s, s);
  VectorU v;
  for (int i = 0; i < kNu; ++i) v(i) = d(rng);
  return v;
}

}  // namespace

TEST(BoxQp, InactiveBoundsGiveTheNewtonStep) {
  std::mt19937 rng(1);
  const MatrixU H = random_spd(rng);
  const VectorU q = random_vec(rng, 1.0);
  BoxQpSolution sol;
  ASSERT_TRUE(box_qp_solve(H, q, VectorU::Constant(-1e6), VectorU::Constant(1e6), VectorU::Zero(), {}, sol));
  const VectorU x_star = -H.inverse() * q;
  EXPECT_LT((sol.x - x_star).norm(), 1e-9);
  EXPECT_LT((sol.Hff_inv - H.inverse()).norm(), 1e-9);
  for (bool c : sol.clamped) EXPECT_FALSE(c);
}

TEST(BoxQp, ConstrainedSolutionsSatisfyKkt) {
  std::mt19937 rng(7);
  int some_clamped = 0;
  for (int trial = 0; trial < 200; ++trial) {
    const MatrixU H = random_spd(rng);
    const VectorU q = random_vec(rng, 5.0);
    const VectorU lb = -VectorU::Constant(0.5) - random_vec(rng, 0.4).cwiseAbs();
    const VectorU ub = VectorU::Constant(0.5) + random_vec(rng, 0.4).cwiseAbs();
    BoxQpOptions opt;
    opt.th_grad = 1e-10;
    BoxQpSolution sol;
    ASSERT_TRUE(box_qp_solve(H, q, lb, ub, random_vec(rng, 1.0), opt, sol));
    const VectorU g = q + H * sol.x;
    for (int i = 0; i < kNu; ++i) {
      ASSERT_GE(sol.x(i), lb(i));
      ASSERT_LE(sol.x(i), ub(i));
      if (sol.x(i) > lb(i) && sol.x(i) < ub(i)) {
        EXPECT_NEAR(g(i), 0.0, 1e-7) << "trial " << trial << " i " << i;
      } else if (sol.x(i) == lb(i)) {
        EXPECT_GE(g(i), -1e-7);
        ++some_clamped;
      } else {
        EXPECT_LE(g(i), 1e-7);
        ++some_clamped;
      }
    }
    // Free-block inverse: Hff_inv * H restricted to the free set is the identity.
    for (int i = 0; i < kNu; ++i) {
      for (int j = 0; j < kNu; ++j) {
        if (sol.clamped[static_cast<std::size_t>(i)] || sol.clamped[static_cast<std::size_t>(j)]) {
          EXPECT_EQ(sol.Hff_inv(i, j), 0.0);
          continue;
        }
        double s = 0.0;
        for (int l = 0; l < kNu; ++l)
          if (!sol.clamped[static_cast<std::size_t>(l)]) s += sol.Hff_inv(i, l) * H(l, j);
        EXPECT_NEAR(s, i == j ? 1.0 : 0.0, 1e-9);
      }
    }
  }
  EXPECT_GT(some_clamped, 100);  // the test really exercised active bounds
}

TEST(BoxQp, IndefiniteFreeBlockIsReported) {
  MatrixU H = MatrixU::Identity();
  H(2, 2) = -1.0;
  BoxQpSolution sol;
  EXPECT_FALSE(box_qp_solve(H, VectorU::Ones(), VectorU::Constant(-10), VectorU::Constant(10), VectorU::Zero(),
                            {}, sol));
}

TEST(BoxQp, AWarmStartWithinTheToleranceStillGetsANewtonStep) {
  // box-FDDP's case near convergence: a small Hessian (a light control regularisation), a small gradient,
  // and the warm start with the wrong sign (Crocoddyl passes +k while the QP variable is -k). At x0 = -x*
  // the gradient q + H x0 = 2 q is already below th_grad = 1e-5: a stopping test before the first step
  // would return x0 (the step reversed); the QP must return x*.
  std::mt19937 rng(3);
  const MatrixU H = 1e-4 * random_spd(rng);
  const VectorU x_star = random_vec(rng, 0.01);
  const VectorU q = -H * x_star;
  ASSERT_LT((q + H * (-x_star)).lpNorm<Eigen::Infinity>(), 1e-5);  // the trap is set
  BoxQpSolution sol;
  ASSERT_TRUE(box_qp_solve(H, q, VectorU::Constant(-1.0), VectorU::Constant(1.0), -x_star, {}, sol));
  EXPECT_LT((sol.x - x_star).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_TRUE(sol.converged);
  EXPECT_EQ(sol.iterations, 1);  // the free gradient before the step was within th_grad
}

TEST(BoxQp, ActiveBoundsFromAFarWarmStart) {
  // The stop test looks at the free gradient only: with bounds active the clamped entries keep a nonzero
  // gradient (the multipliers) and the QP still stops, after a few iterations, at the KKT point.
  MatrixU H = MatrixU::Identity();
  H(0, 1) = H(1, 0) = 0.5;
  VectorU q = VectorU::Zero();
  q(0) = -4.0;  // unconstrained x0 = 16/3 > ub
  q(1) = 0.2;   // x1 = -(q1 + 0.5 x0) = -0.7 once x0 sits at its bound: free
  BoxQpSolution sol;
  ASSERT_TRUE(box_qp_solve(H, q, VectorU::Constant(-1.0), VectorU::Constant(1.0), VectorU::Constant(-1.0), {}, sol));
  EXPECT_TRUE(sol.converged);
  EXPECT_LT(sol.iterations, 10);
  EXPECT_EQ(sol.x(0), 1.0);
  EXPECT_TRUE(sol.clamped[0]);
  EXPECT_LT((q + H * sol.x)(0), -1.0);  // the bound's multiplier: far from zero
  EXPECT_NEAR(sol.x(1), -0.7, 1e-12);
  EXPECT_FALSE(sol.clamped[1]);
  EXPECT_EQ(sol.Hff_inv.row(0).norm(), 0.0);
  EXPECT_NEAR(sol.Hff_inv(1, 1), 1.0, 1e-15);
}

TEST(BoxQp, NonFiniteInputIsReported) {
  BoxQpSolution sol;
  VectorU q = VectorU::Ones();
  q(3) = std::nan("");
  EXPECT_FALSE(box_qp_solve(MatrixU::Identity(), q, VectorU::Constant(-1), VectorU::Constant(1), VectorU::Zero(), {}, sol));
  MatrixU H = MatrixU::Identity();
  H(2, 5) = H(5, 2) = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(box_qp_solve(H, VectorU::Ones(), VectorU::Constant(-1), VectorU::Constant(1), VectorU::Zero(), {}, sol));
}
