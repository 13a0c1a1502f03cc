// The paper's cost terms, as residual + weight + activation (Crocoddyl conventions):
//
//   term            residual r                    activation                   contributes
//   ee_position     p(q) - p*                     quadratic                    w/2 |r|^2
//   ee_velocity     J_lin(q) v  (world axes)      quadratic (a = 1,1,1)        w/2 |r|^2
//   state_reg       x - x_ref                     weighted quadratic, a (14)   w/2 sum a_i r_i^2
//   control_reg     u - u_ref  or  u - g(q)       quadratic                    w/2 |r|^2
//   state_limits    x                             quadratic barrier [lb, ub]   w/2 |max(r-ub,0)+min(r-lb,0)|^2
//
// Gradients are analytic, Hessians Gauss-Newton: for a = w/2 r^T A r,  l_z = w R_z^T A r,
// l_zz = w R_z^T A R_z with R_z = dr/dz, z = (x, u), and for the barrier A = diag(r <= lb or r >= ub).
// The ee_velocity residual Jacobian is [d(Jv)/dq, J]; control_reg with gravity_q has R = [-dg/dq, 0, I].
//
// Crocoddyl compatibility (ee_velocity_pinocchio_dq, default on): Crocoddyl's ResidualModelFrameVelocity
// takes dr/dq from Pinocchio's getFrameVelocityDerivatives(LOCAL_WORLD_ALIGNED), whose linear rows are
// d(J_lin v)/dq - [omega]x J_lin (omega = J_ang v, the frame's angular velocity in world axes): the term
// from the motion of the frame origin is missing, so it is not the exact derivative. The reference
// optima were computed with it; with the flag off the exact derivative is used (a slightly different,
// exactly stationary optimum).
// A running node contributes dt * sum of its terms, the terminal node the plain sum (no control term).
#pragma once

#include "solver/robot_model.hpp"

namespace solver {

enum class ControlReference : std::uint8_t {
  Constant,   // u_ref = control_ref_value ('zero' and 'gravity_q0' are resolved to constants)
  GravityQ0,  // u_ref = g(q0) of the problem's x0, resolved once by FddpSolver::init()
  GravityQ,   // u_ref = g(q_k): residual u - g(q), depends on q
};

// --- Evaluation of single terms, for tests and tools (the solver uses the fused versions in node.hpp).
enum class CostTerm : std::uint8_t { EePosition, EeVelocity, StateReg, ControlReg, StateLimits };

namespace generic {

// The cost terms of one node. A weight of 0 switches a term off.
template <int Nq>
struct NodeCosts {
  double ee_position_weight = 0.0;
  Vector3 ee_position_target = Vector3::Zero();

  double ee_velocity_weight = 0.0;
  bool ee_velocity_pinocchio_dq = true;  // Crocoddyl/Pinocchio LWA q-derivative (see above)

  double state_weight = 0.0;
  VectorX<Nq> state_ref = VectorX<Nq>::Zero();
  VectorX<Nq> state_activation = VectorX<Nq>::Ones();  // a_i of the weighted quadratic activation

  double control_weight = 0.0;  // ignored on the terminal node
  ControlReference control_ref = ControlReference::Constant;
  VectorU<Nq> control_ref_value = VectorU<Nq>::Zero();

  double limits_weight = 0.0;
  VectorX<Nq> limits_lower = VectorX<Nq>::Constant(-1e20);
  VectorX<Nq> limits_upper = VectorX<Nq>::Constant(1e20);
};

// Checks finiteness, non-negative weights and activations, lower <= upper.
// Returns nullptr when valid, else the name of the offending field.
template <int Nq>
const char* validate_node_costs(const NodeCosts<Nq>& c) noexcept;

// Value, gradient and Gauss-Newton Hessian of one term (unscaled: no dt, weight included).
// u may be nullptr for a terminal node (then the control term is zero and the u-parts are zero).
template <int Nq>
struct CostDerivatives {
  double value = 0.0;
  VectorX<Nq> Lx;
  VectorU<Nq> Lu;
  MatrixX<Nq> Lxx;
  MatrixXU<Nq> Lxu;
  MatrixU<Nq> Luu;
};
template <int Nq>
void evaluate_cost_term(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, CostTerm term, const VectorX<Nq>& x,
                        const VectorU<Nq>* u, CostDerivatives<Nq>& out) noexcept;
template <int Nq>
double cost_term_value(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, CostTerm term, const VectorX<Nq>& x,
                       const VectorU<Nq>* u) noexcept;

}  // namespace generic

// The 7-joint robot.
using NodeCosts = generic::NodeCosts<7>;
using CostDerivatives = generic::CostDerivatives<7>;
inline const char* validate_node_costs(const NodeCosts& c) noexcept { return generic::validate_node_costs<7>(c); }
inline void evaluate_cost_term(const RobotModel& robot, const NodeCosts& costs, CostTerm term, const VectorX& x,
                               const VectorU* u, CostDerivatives& out) noexcept {
  generic::evaluate_cost_term<7>(robot, costs, term, x, u, out);
}
inline double cost_term_value(const RobotModel& robot, const NodeCosts& costs, CostTerm term, const VectorX& x,
                              const VectorU* u) noexcept {
  return generic::cost_term_value<7>(robot, costs, term, x, u);
}

}  // namespace solver
