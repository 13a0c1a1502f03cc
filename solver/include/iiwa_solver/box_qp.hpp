// Box-constrained QP for the control step of box-FDDP (Crocoddyl's BoxQP, fixed size 7, no heap):
//
//   min_x  1/2 x^T H x + q^T x   s.t.  lb <= x <= ub
//
// Projected Newton (Bertsekas 1982): at x (projected on the box), g = q + H x; index i is clamped when
// (x_i = lb_i and g_i > 0) or (x_i = ub_i and g_i < 0), else free. Stop when |g|_inf <= th_grad or no
// index is free. Otherwise the Newton step on the free set, dx_f = -H_ff^-1 (q_f + H_fc x_c) - x_f
// (dx_c = 0), with a projected backtracking line search (alpha = 1, 1/2, ..., 1/512), accepted when
// f(x) - f(x_new) > th_acceptstep * g^T (x - x_new).
// The solution carries H_ff^-1 scattered into a 7x7 matrix (zero rows/columns for clamped indices): it
// gives the feedback gain restricted to the free controls.
#pragma once

#include <array>

#include "iiwa_solver/types.hpp"

namespace iiwa_solver {

struct BoxQpOptions {
  int max_iterations = 100;
  double th_acceptstep = 0.1;
  double th_grad = 1e-5;
  double reg = 0.0;  // added to the diagonal of H_ff
};

struct BoxQpSolution {
  VectorU x;
  MatrixU Hff_inv;                    // free-block inverse, embedded
  std::array<bool, kNu> clamped{};    // clamped set at the solution
  int iterations = 0;
};

// Returns false when the free block of H is not positive definite (the caller treats it like a failed
// Cholesky: more regularisation).
bool box_qp_solve(const MatrixU& H, const VectorU& q, const VectorU& lb, const VectorU& ub,
                  const VectorU& xinit, const BoxQpOptions& options, BoxQpSolution& sol) noexcept;

}  // namespace iiwa_solver
