// One shooting node: its value (cost and next state) and its linearisation, in the structured form the
// backward pass uses.
//
// Dynamics (Crocoddyl's IntegratedActionModelEuler on a Euclidean state):
//   v+ = v + dt a(q, v, u),   q+ = q + dt v+ = q + dt v + dt^2 a
// so with Phi = [[I, dt I], [0, I]], E = [dt^2 I; dt I] and A = [da/dq, da/dv], B = da/du = M^-1:
//   Fx = Phi + E A,   Fu = E B.
// We store A^T (14x7, padded) and B (7x7) only, never the dense 14x14 Fx / 14x7 Fu.
//
// Costs: a running node stores dt * (Lx, Lu, Lxx, Lxu, Luu) of its terms (costs.hpp), the terminal
// node the plain sum. Everything state-indexed is in the padded 16 layout of types.hpp.
#pragma once

#include <limits>

#include "solver/costs.hpp"

namespace solver {

struct RunningLinearisation {
  MatrixPU At;   // A^T = (da/dx)^T, padded rows (rows 7 and 15 zero)
  MatrixU B;     // da/du = M^-1
  Eigen::Matrix<double, 8, kNu> Bt8;  // B^T with a zero 8th row (vectorised 7x7 products)
  // The cost terms' robot quantities from the same robot pass as A and B (RobotModel::node_derivatives),
  // valid for the state kin_at only: the cost functions below use them when called at exactly that state
  // and compute their own otherwise (a node whose A, B were copied or interpolated, a new trajectory).
  NodeKinematics kin;
  VectorX kin_at = VectorX::Constant(std::numeric_limits<double>::quiet_NaN());
  VectorP Lx;
  VectorU Lu;
  MatrixP Lxx;
  MatrixPU Lxu;
  MatrixU Luu;
};

struct TerminalLinearisation {
  VectorP Lx;
  MatrixP Lxx;
};

// Value of a running node: returns dt * l(x, u) and writes f(x, u) to xnext.
double running_calc(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                    const VectorU& u, VectorX& xnext) noexcept;
// Value of the terminal node, l_N(x).
double terminal_calc(const RobotModel& robot, const NodeCosts& costs, const VectorX& x) noexcept;

// The two halves of a running node's linearisation: the dynamics part (A, At, B, Bt8, and kin from the
// same robot pass; writes f(x, u)) and the cost part (Lx, Lu, Lxx, Lxu, Luu; returns dt * l), which reads
// kin when the dynamics part ran at the same x.
void running_linearise_dynamics(const RobotModel& robot, double dt, const VectorX& x, const VectorU& u,
                                VectorX& xnext, RunningLinearisation& lin) noexcept;
double running_linearise_costs(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                               const VectorU& u, RunningLinearisation& lin) noexcept;
// Running cost value only, dt * l(x, u); with `lin`, from its kinematics when they are for x.
double running_cost(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                    const VectorU& u, const RunningLinearisation* lin = nullptr) noexcept;

// Value and linearisation of a running node at (x, u): returns dt * l, writes f(x, u) and the derivatives.
double running_linearise(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                         const VectorU& u, VectorX& xnext, RunningLinearisation& lin) noexcept;
double terminal_linearise(const RobotModel& robot, const NodeCosts& costs, const VectorX& x,
                          TerminalLinearisation& lin) noexcept;

// Dense (14-layout) copies of a linearisation, for tests: Fx = Phi + E A, Fu = E B.
struct DenseLinearisation {
  MatrixX Fx;
  MatrixXU Fu;
  VectorX Lx;
  VectorU Lu;
  MatrixX Lxx;
  MatrixXU Lxu;
  MatrixU Luu;
};
void to_dense(const RunningLinearisation& lin, double dt, DenseLinearisation& out) noexcept;
void to_dense(const TerminalLinearisation& lin, DenseLinearisation& out) noexcept;

}  // namespace solver
