// Projected-Newton box QP (see box_qp.hpp). Fixed size: the free block is handled by replacing the
// clamped rows/columns of H with the identity, so every factorisation is a 7x7 LLT without gathering.
#include "iiwa_solver/box_qp.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

namespace iiwa_solver {

namespace {

// Inverse of H_ff embedded in 7x7 (zeros on clamped rows/cols). False if H_ff is not PD.
bool free_block_inverse(const MatrixU& H, const std::array<bool, kNu>& clamped, double reg,
                        MatrixU& inv) noexcept {
  MatrixU Ht = H;
  for (int i = 0; i < kNu; ++i) {
    if (clamped[static_cast<std::size_t>(i)]) {
      Ht.row(i).setZero();
      Ht.col(i).setZero();
      Ht(i, i) = 1.0;
    } else if (reg != 0.0) {
      Ht(i, i) += reg;
    }
  }
  const Eigen::LLT<MatrixU> llt(Ht);
  if (llt.info() != Eigen::Success) return false;
  inv = llt.solve(MatrixU::Identity());
  if (!inv.allFinite()) return false;
  for (int i = 0; i < kNu; ++i) {
    if (clamped[static_cast<std::size_t>(i)]) {
      inv.row(i).setZero();
      inv.col(i).setZero();
    }
  }
  return true;
}

}  // namespace

bool box_qp_solve(const MatrixU& H, const VectorU& q, const VectorU& lb, const VectorU& ub,
                  const VectorU& xinit, const BoxQpOptions& options, BoxQpSolution& sol) noexcept {
  VectorU x = xinit.cwiseMin(ub).cwiseMax(lb);  // feasible warm start
  std::array<bool, kNu> inv_set{};              // clamped set the current sol.Hff_inv belongs to
  bool have_inv = false;
  for (int it = 0; it < options.max_iterations; ++it) {
    const VectorU g = q + H * x;
    std::array<bool, kNu> clamped{};
    int nf = 0;
    for (int j = 0; j < kNu; ++j) {
      const bool c = (x(j) == lb(j) && g(j) > 0.0) || (x(j) == ub(j) && g(j) < 0.0);
      clamped[static_cast<std::size_t>(j)] = c;
      nf += c ? 0 : 1;
    }
    sol.clamped = clamped;
    sol.iterations = it;
    if (g.lpNorm<Eigen::Infinity>() <= options.th_grad || nf == 0) {
      if (!have_inv || inv_set != clamped) {
        if (!free_block_inverse(H, clamped, options.reg, sol.Hff_inv)) return false;
      }
      sol.x = x;
      return true;
    }
    if (!free_block_inverse(H, clamped, options.reg, sol.Hff_inv)) return false;
    inv_set = clamped;
    have_inv = true;
    // Newton step on the free set: dx_f = -Hff^-1 (q_f + H_fc x_c) - x_f, dx_c = 0.
    VectorU xc = x;
    VectorU xf = x;
    for (int j = 0; j < kNu; ++j) {
      if (clamped[static_cast<std::size_t>(j)]) {
        xf(j) = 0.0;
      } else {
        xc(j) = 0.0;
      }
    }
    const VectorU rhs = q + H * xc;
    const VectorU dx = -(sol.Hff_inv * rhs) - xf;
    const double fold = 0.5 * x.dot(H * x) + q.dot(x);
    double alpha = 1.0;
    for (int n = 0; n < 10; ++n, alpha *= 0.5) {
      const VectorU xnew = (x + alpha * dx).cwiseMin(ub).cwiseMax(lb);
      const double fnew = 0.5 * xnew.dot(H * xnew) + q.dot(xnew);
      if (fold - fnew > options.th_acceptstep * g.dot(x - xnew)) {
        x = xnew;
        break;
      }
    }
  }
  sol.x = x;
  sol.iterations = options.max_iterations;
  return true;
}

}  // namespace iiwa_solver
