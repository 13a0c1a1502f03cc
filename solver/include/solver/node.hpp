// One shooting node: its value (cost and next state) and its linearisation, in the structured form the
// backward pass uses.
//
// Dynamics (Crocoddyl's IntegratedActionModelEuler on a Euclidean state):
//   v+ = v + dt a(q, v, u),   q+ = q + dt v+ = q + dt v + dt^2 a
// so with Phi = [[I, dt I], [0, I]], E = [dt^2 I; dt I] and A = [da/dq, da/dv], B = da/du = M^-1:
//   Fx = Phi + E A,   Fu = E B.
// We store A^T (2N x N, padded to 16 x N) and B (N x N) only, never the dense 2N x 2N Fx / 2N x N Fu
// (N joints; 14x7 etc. on the iiwa).
//
// Costs: a running node stores dt * (Lx, Lu, Lxx, Lxu, Luu) of its terms (costs.hpp), the terminal
// node the plain sum. Everything state-indexed is in the padded 16 layout of types.hpp.
#pragma once

#include <limits>

#include "solver/costs.hpp"

namespace solver {

namespace generic {

template <int Nq>
struct RunningLinearisation {
  MatrixPU<Nq> At;   // A^T = (da/dx)^T, padded rows (the padding rows zero)
  MatrixU<Nq> B;     // da/du = M^-1
  Eigen::Matrix<double, 8, kNu<Nq>> Bt8;  // B^T with zero rows up to 8 (vectorised products)
  // The cost terms' robot quantities from the same robot pass as A and B (RobotModel::node_derivatives),
  // valid for the state kin_at only: the cost functions below use them when called at exactly that state
  // and compute their own otherwise (a node whose A, B were copied or interpolated, a new trajectory).
  NodeKinematics<Nq> kin;
  VectorX<Nq> kin_at = VectorX<Nq>::Constant(std::numeric_limits<double>::quiet_NaN());
  VectorP Lx;
  VectorU<Nq> Lu;
  MatrixP Lxx;
  MatrixPU<Nq> Lxu;
  MatrixU<Nq> Luu;
};

struct TerminalLinearisation {
  VectorP Lx;
  MatrixP Lxx;
};

// Value of a running node: returns dt * l(x, u) and writes f(x, u) to xnext.
template <int Nq>
double running_calc(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, double dt, const VectorX<Nq>& x,
                    const VectorU<Nq>& u, VectorX<Nq>& xnext) noexcept;
// Value of the terminal node, l_N(x).
template <int Nq>
double terminal_calc(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, const VectorX<Nq>& x) noexcept;

// The two halves of a running node's linearisation: the dynamics part (A, At, B, Bt8, and kin from the
// same robot pass; writes f(x, u)) and the cost part (Lx, Lu, Lxx, Lxu, Luu; returns dt * l), which reads
// kin when the dynamics part ran at the same x.
template <int Nq>
void running_linearise_dynamics(const RobotModel<Nq>& robot, double dt, const VectorX<Nq>& x, const VectorU<Nq>& u,
                                VectorX<Nq>& xnext, RunningLinearisation<Nq>& lin) noexcept;
template <int Nq>
double running_linearise_costs(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, double dt, const VectorX<Nq>& x,
                               const VectorU<Nq>& u, RunningLinearisation<Nq>& lin) noexcept;
// Running cost value only, dt * l(x, u); with `lin`, from its kinematics when they are for x.
template <int Nq>
double running_cost(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, double dt, const VectorX<Nq>& x,
                    const VectorU<Nq>& u, const RunningLinearisation<Nq>* lin = nullptr) noexcept;

// Value and linearisation of a running node at (x, u): returns dt * l, writes f(x, u) and the derivatives.
template <int Nq>
double running_linearise(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, double dt, const VectorX<Nq>& x,
                         const VectorU<Nq>& u, VectorX<Nq>& xnext, RunningLinearisation<Nq>& lin) noexcept;
template <int Nq>
double terminal_linearise(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, const VectorX<Nq>& x,
                          TerminalLinearisation& lin) noexcept;

// Dense (2N-layout) copies of a linearisation, for tests: Fx = Phi + E A, Fu = E B.
template <int Nq>
struct DenseLinearisation {
  MatrixX<Nq> Fx;
  MatrixXU<Nq> Fu;
  VectorX<Nq> Lx;
  VectorU<Nq> Lu;
  MatrixX<Nq> Lxx;
  MatrixXU<Nq> Lxu;
  MatrixU<Nq> Luu;
};
template <int Nq>
void to_dense(const RunningLinearisation<Nq>& lin, double dt, DenseLinearisation<Nq>& out) noexcept;
template <int Nq>
void to_dense(const TerminalLinearisation& lin, DenseLinearisation<Nq>& out) noexcept;

}  // namespace generic

// The 7-joint robot.
using RunningLinearisation = generic::RunningLinearisation<7>;
using TerminalLinearisation = generic::TerminalLinearisation;
using DenseLinearisation = generic::DenseLinearisation<7>;
inline double running_calc(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                           const VectorU& u, VectorX& xnext) noexcept {
  return generic::running_calc<7>(robot, costs, dt, x, u, xnext);
}
inline double terminal_calc(const RobotModel& robot, const NodeCosts& costs, const VectorX& x) noexcept {
  return generic::terminal_calc<7>(robot, costs, x);
}
inline void running_linearise_dynamics(const RobotModel& robot, double dt, const VectorX& x, const VectorU& u,
                                       VectorX& xnext, RunningLinearisation& lin) noexcept {
  generic::running_linearise_dynamics<7>(robot, dt, x, u, xnext, lin);
}
inline double running_linearise_costs(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                                      const VectorU& u, RunningLinearisation& lin) noexcept {
  return generic::running_linearise_costs<7>(robot, costs, dt, x, u, lin);
}
inline double running_cost(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                           const VectorU& u, const RunningLinearisation* lin = nullptr) noexcept {
  return generic::running_cost<7>(robot, costs, dt, x, u, lin);
}
inline double running_linearise(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                                const VectorU& u, VectorX& xnext, RunningLinearisation& lin) noexcept {
  return generic::running_linearise<7>(robot, costs, dt, x, u, xnext, lin);
}
inline double terminal_linearise(const RobotModel& robot, const NodeCosts& costs, const VectorX& x,
                                 TerminalLinearisation& lin) noexcept {
  return generic::terminal_linearise<7>(robot, costs, x, lin);
}
inline void to_dense(const RunningLinearisation& lin, double dt, DenseLinearisation& out) noexcept {
  generic::to_dense<7>(lin, dt, out);
}
inline void to_dense(const TerminalLinearisation& lin, DenseLinearisation& out) noexcept {
  generic::to_dense<7>(lin, out);
}

}  // namespace solver
