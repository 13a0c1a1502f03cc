// Box-constrained QP for the control step of box-FDDP (the algorithm of Crocoddyl 3.0.1's BoxQP, fixed
// size N = the joint count, no heap):
//
//   min_x  f(x) = 1/2 x^T H x + q^T x   s.t.  lb <= x <= ub
//
// Projected Newton (Bertsekas 1982). x starts at the warm start projected on the box. Each iteration:
//   g = q + H x;  index i is clamped when (x_i = lb_i and g_i > 0) or (x_i = ub_i and g_i < 0), else free;
//   Newton step on the free set, dx_f = -H_ff^-1 g_f (dx_c = 0);
//   projected backtracking line search, x(a) = clamp(x + a dx), a = 1, 1/2, ..., 1/512, accepted when
//     f(x(a)) < f(x) + th_acceptstep * g . (x - x(a))
//   (g . (x - x(a)) > 0 is the decrease the gradient predicts: the test lets f rise by a fraction of it,
//   which is Crocoddyl's test: it writes f(x) - f(x(a)) > th_acceptstep * g' . (x - x(a)) with the free
//   entries of g' = -g);
//   then the iteration ends the solve when |g_f|_inf <= th_grad (the free gradient before the step).
// So every solve takes at least one Newton step from its warm start, and the stop test looks at the free
// gradient only: a clamped entry's gradient is the bound's multiplier, not a residual. The solution
// reports the clamped set and H_ff^-1 of the last iteration (the set the last Newton step was taken on),
// H_ff^-1 scattered into an N x N matrix with zero rows/columns for clamped indices: box-FDDP's feedback
// gain acts on the free controls only, K = H_ff^-1 Q_ux.
//
// Why the acceptance test matters: box-FDDP's H = Q_uu can be small (~1e-4 with a light control
// regularisation) while th_grad is absolute (1e-5), so any point within the tolerance is a fair stop and
// the line search decides which one the QP returns. With Armijo's sufficient decrease instead (f must
// fall by th_acceptstep * g . (x - x(a))), the optimum of box_public.json's box-n30 problem is the same
// to 1.6e-11 but box-FDDP needs 64 iterations instead of Crocoddyl's 37.
//
// Differences from Crocoddyl's BoxQP (same iterates):
//  - when no step length passes, the solve ends with x unchanged (Crocoddyl repeats the same iteration
//    up to max_iterations and returns the same x);
//  - H_ff^-1 is only refactorised when the clamped set changes (the same matrix otherwise).
#pragma once

#include <array>

#include "solver/types.hpp"

namespace solver {

// The projected line search's step lengths 1, 1/2, ..., 1/512: at most this many trials per iteration.
inline constexpr int kBoxQpLineSearchTrials = 10;

struct BoxQpOptions {
  int max_iterations = 100;
  double th_acceptstep = 0.1;
  double th_grad = 1e-5;
  double reg = 0.0;  // added to the diagonal of H (f gets reg/2 |x|^2)
  // Timing analysis only (solver::WorstPath): every iteration refactorises H_ff, tries all
  // kBoxQpLineSearchTrials step lengths and rejects them, and neither stop test ends the solve, so it
  // runs max_iterations iterations at the warm start (x = the projected warm start).
  bool force_max_iterations = false;
};

namespace generic {

template <int Nq>
struct BoxQpSolution {
  VectorU<Nq> x;
  MatrixU<Nq> Hff_inv;                    // free-block inverse, embedded
  std::array<bool, kNu<Nq>> clamped{};    // clamped set of the last iteration
  int iterations = 0;                 // Newton steps taken
  bool converged = false;             // the free-gradient test passed
};

// Returns false when the free block of H is not positive definite or a value is not finite (the caller
// treats it like a failed Cholesky: more regularisation).
template <int Nq>
bool box_qp_solve(const MatrixU<Nq>& H, const VectorU<Nq>& q, const VectorU<Nq>& lb, const VectorU<Nq>& ub,
                  const VectorU<Nq>& xinit, const BoxQpOptions& options, BoxQpSolution<Nq>& sol) noexcept;

}  // namespace generic

// The 7-joint robot.
using BoxQpSolution = generic::BoxQpSolution<7>;
inline bool box_qp_solve(const MatrixU& H, const VectorU& q, const VectorU& lb, const VectorU& ub,
                         const VectorU& xinit, const BoxQpOptions& options, BoxQpSolution& sol) noexcept {
  return generic::box_qp_solve<7>(H, q, lb, ub, xinit, options, sol);
}

}  // namespace solver
