// Box-QP: unconstrained solution, KKT conditions of constrained solutions, the free-block inverse.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <random>

#include "iiwa_solver/box_qp.hpp"

using namespace iiwa_solver;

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
