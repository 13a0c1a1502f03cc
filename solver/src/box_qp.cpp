// Projected-Newton box QP (see box_qp.hpp). Fixed size: the free block is handled by replacing the
// clamped rows/columns of H with the identity, so every factorisation is an N x N LDL^T without gathering.
#include "solver/box_qp.hpp"

#include "kernels.hpp"

namespace solver::generic {

namespace {

template <int Nq>
using IndexSet = std::array<bool, kNu<Nq>>;

// Inverse of H_ff embedded in N x N (zeros on clamped rows/cols). False if H_ff is not positive definite.
template <int Nq>
bool free_block_inverse(const MatrixU<Nq>& H, const IndexSet<Nq>& clamped, MatrixU<Nq>& inv) noexcept {
  MatrixU<Nq> Hf = H;
  for (int i = 0; i < kNu<Nq>; ++i) {
    if (!clamped[static_cast<std::size_t>(i)]) continue;
    Hf.row(i).setZero();
    Hf.col(i).setZero();
    Hf(i, i) = 1.0;
  }
  detail::Ldlt<Nq> f;
  if (!detail::ldlt(Hf, f)) return false;
  detail::ldlt_inverse(f, inv);
  for (int i = 0; i < kNu<Nq>; ++i) {
    if (!clamped[static_cast<std::size_t>(i)]) continue;
    inv.row(i).setZero();
    inv.col(i).setZero();
  }
  return inv.allFinite();
}

template <int Nq>
inline double objective(const MatrixU<Nq>& H, const VectorU<Nq>& q, const VectorU<Nq>& x) noexcept {
  return 0.5 * x.dot(H * x) + q.dot(x);
}

template <int Nq>
inline VectorU<Nq> project(const VectorU<Nq>& x, const VectorU<Nq>& lb, const VectorU<Nq>& ub) noexcept {
  return x.cwiseMin(ub).cwiseMax(lb);
}

// Projected backtracking line search along dx; true (and x updated) when a step length passed the
// acceptance test of box_qp.hpp, f(x(a)) < f(x) + th_acceptstep * g . (x - x(a)).
template <int Nq>
bool line_search(const MatrixU<Nq>& H, const VectorU<Nq>& q, const VectorU<Nq>& lb, const VectorU<Nq>& ub, const VectorU<Nq>& g,
                 const VectorU<Nq>& dx, double th_acceptstep, bool reject, VectorU<Nq>& x) noexcept {
  const double fold = objective(H, q, x);
  double alpha = 1.0;
  for (int n = 0; n < kBoxQpLineSearchTrials; ++n, alpha *= 0.5) {
    const VectorU<Nq> xnew = project<Nq>(x + alpha * dx, lb, ub);
    const bool pass = objective(H, q, xnew) - fold < th_acceptstep * g.dot(x - xnew);
    if (pass && !reject) {
      x = xnew;
      return true;
    }
  }
  return false;
}

}  // namespace

template <int Nq>
bool box_qp_solve(const MatrixU<Nq>& H, const VectorU<Nq>& q, const VectorU<Nq>& lb, const VectorU<Nq>& ub,
                  const VectorU<Nq>& xinit, const BoxQpOptions& options, BoxQpSolution<Nq>& sol) noexcept {
  if (!H.allFinite() || !q.allFinite() || !xinit.allFinite()) return false;
  MatrixU<Nq> Hr = H;
  if (options.reg != 0.0) Hr.diagonal().array() += options.reg;
  VectorU<Nq> x = project<Nq>(xinit, lb, ub);  // feasible warm start
  IndexSet<Nq> inv_set{};                   // clamped set sol.Hff_inv belongs to
  bool have_inv = false;
  sol.converged = false;
  int it = 0;
  while (it < options.max_iterations) {
    ++it;
    const VectorU<Nq> g = q + Hr * x;
    IndexSet<Nq> clamped{};
    VectorU<Nq> gf = g;  // free gradient
    for (int j = 0; j < kNu<Nq>; ++j) {
      const bool c = (x(j) == lb(j) && g(j) > 0.0) || (x(j) == ub(j) && g(j) < 0.0);
      clamped[static_cast<std::size_t>(j)] = c;
      if (c) gf(j) = 0.0;
    }
    if (!have_inv || clamped != inv_set || options.force_max_iterations) {
      if (!free_block_inverse(Hr, clamped, sol.Hff_inv)) return false;
      inv_set = clamped;
      have_inv = true;
    }
    sol.clamped = clamped;
    const VectorU<Nq> dx = -(sol.Hff_inv * gf);  // Newton step on the free set, zero on the clamped one
    const bool forced = options.force_max_iterations;
    const bool moved = (forced || !dx.isZero(0.0)) && line_search(Hr, q, lb, ub, g, dx, options.th_acceptstep, forced, x);
    if (forced) continue;  // the worst path: every iteration, to max_iterations
    if (gf.template lpNorm<Eigen::Infinity>() <= options.th_grad) {
      sol.converged = true;
      break;
    }
    if (!moved) break;  // no step length decreases f: the next iteration would be this one again
  }
  sol.x = x;
  sol.iterations = it;
  return true;
}

#define SOLVER_INSTANTIATE(Nq)                                                                         \
  template bool box_qp_solve(const MatrixU<Nq>&, const VectorU<Nq>&, const VectorU<Nq>&, const VectorU<Nq>&, \
                             const VectorU<Nq>&, const BoxQpOptions&, BoxQpSolution<Nq>&) noexcept;
SOLVER_JOINT_COUNTS(SOLVER_INSTANTIATE)
#undef SOLVER_INSTANTIATE

}  // namespace solver::generic
