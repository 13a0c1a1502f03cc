// Validation and single-term evaluation of the cost terms (costs.hpp).
#include "solver/costs.hpp"

#include <cmath>

#include "cost_kernels.hpp"

namespace solver::generic {

namespace {
bool finite_nonneg(double w) noexcept { return std::isfinite(w) && w >= 0.0; }
}  // namespace

template <int Nq>
const char* validate_node_costs(const NodeCosts<Nq>& c) noexcept {
  if (!finite_nonneg(c.ee_position_weight)) return "ee_position.weight";
  if (!c.ee_position_target.allFinite()) return "ee_position.target";
  if (!finite_nonneg(c.ee_velocity_weight)) return "ee_velocity.weight";
  if (!finite_nonneg(c.state_weight)) return "state_reg.weight";
  if (!c.state_ref.allFinite()) return "state_reg.q_ref/v_ref";
  if (!c.state_activation.allFinite() || (c.state_activation.array() < 0.0).any())
    return "state_reg.q_weights/v_weights";
  if (!finite_nonneg(c.control_weight)) return "control_reg.weight";
  if (!c.control_ref_value.allFinite()) return "control_reg.reference";
  if (c.control_ref != ControlReference::Constant && c.control_ref != ControlReference::GravityQ0 &&
      c.control_ref != ControlReference::GravityQ)
    return "control_reg.reference";
  if (!finite_nonneg(c.limits_weight)) return "state_limits.weight";
  if (!c.limits_lower.allFinite()) return "state_limits.lower";
  if (!c.limits_upper.allFinite()) return "state_limits.upper";
  if ((c.limits_lower.array() > c.limits_upper.array()).any()) return "state_limits.lower>upper";
  return nullptr;
}

namespace {
template <int Nq>
NodeCosts<Nq> only(const NodeCosts<Nq>& c, CostTerm term) noexcept {
  NodeCosts<Nq> o = c;
  if (term != CostTerm::EePosition) o.ee_position_weight = 0.0;
  if (term != CostTerm::EeVelocity) o.ee_velocity_weight = 0.0;
  if (term != CostTerm::StateReg) o.state_weight = 0.0;
  if (term != CostTerm::ControlReg) o.control_weight = 0.0;
  if (term != CostTerm::StateLimits) o.limits_weight = 0.0;
  return o;
}

// One term of the costs (the others weighted 0), what it needs, and the robot quantities it reads at x:
// with their derivatives, or the values only.
template <int Nq>
struct TermAt {
  NodeCosts<Nq> c;
  detail::CostNeeds n;
  detail::Kinematics<Nq> k;
};
template <int Nq>
void term_at(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, CostTerm term, const VectorX<Nq>& x, bool has_u,
             bool derivatives, TermAt<Nq>& t) noexcept {
  t.c = only<Nq>(costs, term);
  t.n = detail::cost_needs<Nq>(t.c, has_u);
  const VectorQ<Nq> q = x.template head<kNq<Nq>>();
  const VectorQ<Nq> v = x.template tail<kNv<Nq>>();
  if (derivatives)
    detail::kinematics_derivatives<Nq>(robot, t.n, q, v, t.k);
  else
    detail::kinematics_values<Nq>(robot, t.n, q, v, t.k);
}
}  // namespace

template <int Nq>
void evaluate_cost_term(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, CostTerm term, const VectorX<Nq>& x,
                        const VectorU<Nq>* u, CostDerivatives<Nq>& out) noexcept {
  TermAt<Nq> t;
  term_at<Nq>(robot, costs, term, x, u != nullptr, true, t);
  const NodeCosts<Nq>& c = t.c;
  const detail::CostNeeds& n = t.n;
  const detail::Kinematics<Nq>& k = t.k;
  const VectorQ<Nq> v = x.template tail<kNv<Nq>>();
  VectorP Lx = VectorP::Zero();
  MatrixP Lxx = MatrixP::Zero();
  VectorU<Nq> Lu = VectorU<Nq>::Zero();
  MatrixPU<Nq> Lxu = MatrixPU<Nq>::Zero();
  MatrixU<Nq> Luu = MatrixU<Nq>::Zero();
  detail::PaddedAcc<Nq> acc{Lx, Lxx, &Lu, &Lxu, &Luu};
  double l = 0.0;
  switch (term) {
    case CostTerm::EePosition:
      if (n.position) l = detail::acc_ee_position<Nq>(c, k, 1.0, acc);
      break;
    case CostTerm::EeVelocity:
      if (n.velocity) l = detail::acc_ee_velocity<Nq>(c, k, v, 1.0, acc);
      break;
    case CostTerm::StateReg:
      if (c.state_weight != 0.0) l = detail::acc_state_reg<Nq>(c, x, 1.0, acc);
      break;
    case CostTerm::ControlReg:
      if (u != nullptr && c.control_weight != 0.0) l = detail::acc_control_reg<Nq>(c, k, *u, 1.0, acc);
      break;
    case CostTerm::StateLimits:
      if (c.limits_weight != 0.0) l = detail::acc_state_limits<Nq>(c, x, 1.0, acc);
      break;
  }
  out.value = l;
  unpad<Nq>(Lx, out.Lx);
  out.Lu = Lu;
  for (int i = 0; i < kNx<Nq>; ++i) {
    for (int j = 0; j < kNx<Nq>; ++j) out.Lxx(i, j) = Lxx(detail::pidx<Nq>(i), detail::pidx<Nq>(j));
    out.Lxu.row(i) = Lxu.row(detail::pidx<Nq>(i));
  }
  out.Luu = Luu;
}

template <int Nq>
double cost_term_value(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, CostTerm term, const VectorX<Nq>& x,
                       const VectorU<Nq>* u) noexcept {
  TermAt<Nq> t;
  term_at<Nq>(robot, costs, term, x, u != nullptr, false, t);
  const NodeCosts<Nq>& c = t.c;
  const detail::CostNeeds& n = t.n;
  const detail::Kinematics<Nq>& k = t.k;
  switch (term) {
    case CostTerm::EePosition:
      return n.position ? detail::value_ee_position<Nq>(c, k) : 0.0;
    case CostTerm::EeVelocity:
      return n.velocity ? detail::value_ee_velocity<Nq>(c, k) : 0.0;
    case CostTerm::StateReg:
      return c.state_weight != 0.0 ? detail::value_state_reg<Nq>(c, x) : 0.0;
    case CostTerm::ControlReg:
      return (u != nullptr && c.control_weight != 0.0) ? detail::value_control_reg<Nq>(c, k, *u) : 0.0;
    case CostTerm::StateLimits:
      return c.limits_weight != 0.0 ? detail::value_state_limits<Nq>(c, x) : 0.0;
  }
  return 0.0;
}

#define SOLVER_INSTANTIATE(Nq)                                                                          \
  template const char* validate_node_costs(const NodeCosts<Nq>&) noexcept;                              \
  template void evaluate_cost_term(const RobotModel<Nq>&, const NodeCosts<Nq>&, CostTerm, const VectorX<Nq>&, \
                                   const VectorU<Nq>*, CostDerivatives<Nq>&) noexcept;                  \
  template double cost_term_value(const RobotModel<Nq>&, const NodeCosts<Nq>&, CostTerm, const VectorX<Nq>&,  \
                                  const VectorU<Nq>*) noexcept;
SOLVER_JOINT_COUNTS(SOLVER_INSTANTIATE)
#undef SOLVER_INSTANTIATE

}  // namespace solver::generic
