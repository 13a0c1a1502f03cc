// Node values and linearisations (see node.hpp for the maths).
#include "solver/node.hpp"

#include "cost_kernels.hpp"
#include "kernels.hpp"

namespace solver::generic {

using detail::CostNeeds;
template <int Nq>
using Kinematics = detail::Kinematics<Nq>;

namespace {

template <int Nq>
double node_cost_values(const NodeCosts<Nq>& c, const CostNeeds& n, const Kinematics<Nq>& k, const VectorX<Nq>& x,
                        const VectorU<Nq>* u) noexcept {
  double l = 0.0;
  if (n.position) l += detail::value_ee_position<Nq>(c, k);
  if (n.velocity) l += detail::value_ee_velocity<Nq>(c, k);
  if (c.state_weight != 0.0) l += detail::value_state_reg<Nq>(c, x);
  if (u != nullptr && c.control_weight != 0.0) l += detail::value_control_reg<Nq>(c, k, *u);
  if (c.limits_weight != 0.0) l += detail::value_state_limits<Nq>(c, x);
  return l;
}

template <int Nq>
double node_cost_derivatives(const NodeCosts<Nq>& c, const CostNeeds& n, const Kinematics<Nq>& k, const VectorX<Nq>& x,
                             const VectorU<Nq>* u, double scale, detail::PaddedAcc<Nq>& acc) noexcept {
  double l = 0.0;
  if (n.position) l += detail::acc_ee_position<Nq>(c, k, scale, acc);
  if (n.velocity) l += detail::acc_ee_velocity<Nq>(c, k, x.template tail<kNv<Nq>>(), scale, acc);
  if (c.state_weight != 0.0) l += detail::acc_state_reg<Nq>(c, x, scale, acc);
  if (u != nullptr && c.control_weight != 0.0) l += detail::acc_control_reg<Nq>(c, k, *u, scale, acc);
  if (c.limits_weight != 0.0) l += detail::acc_state_limits<Nq>(c, x, scale, acc);
  return l;
}

template <int Nq>
inline void euler_step(const VectorX<Nq>& x, const VectorQ<Nq>& a, double dt, VectorX<Nq>& xnext) noexcept {
  xnext.template tail<kNv<Nq>>() = x.template tail<kNv<Nq>>() + dt * a;
  xnext.template head<kNq<Nq>>() = x.template head<kNq<Nq>>() + dt * xnext.template tail<kNv<Nq>>();
}

// lin.kin, if it was computed at exactly this state (same numbers, so the same kinematics).
template <int Nq>
const Kinematics<Nq>* kinematics_at(const RunningLinearisation<Nq>* lin, const VectorX<Nq>& x) noexcept {
  return lin != nullptr && (lin->kin_at.array() == x.array()).all() ? &lin->kin : nullptr;
}

}  // namespace

template <int Nq>
double running_calc(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, double dt, const VectorX<Nq>& x,
                    const VectorU<Nq>& u, VectorX<Nq>& xnext) noexcept {
  const VectorQ<Nq> q = x.template head<kNq<Nq>>();
  const VectorQ<Nq> v = x.template tail<kNv<Nq>>();
  VectorQ<Nq> a;
  robot.forward_dynamics(q, v, u, a);
  const CostNeeds n = detail::cost_needs<Nq>(costs, true);
  Kinematics<Nq> k;
  detail::kinematics_values<Nq>(robot, n, q, v, k);
  const double l = node_cost_values<Nq>(costs, n, k, x, &u);
  euler_step<Nq>(x, a, dt, xnext);
  return dt * l;
}

template <int Nq>
double terminal_calc(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, const VectorX<Nq>& x) noexcept {
  const VectorQ<Nq> q = x.template head<kNq<Nq>>();
  const VectorQ<Nq> v = x.template tail<kNv<Nq>>();
  const CostNeeds n = detail::cost_needs<Nq>(costs, false);
  Kinematics<Nq> k;
  detail::kinematics_values<Nq>(robot, n, q, v, k);
  return node_cost_values<Nq>(costs, n, k, x, nullptr);
}

template <int Nq>
void running_linearise_dynamics(const RobotModel<Nq>& robot, double dt, const VectorX<Nq>& x, const VectorU<Nq>& u,
                                VectorX<Nq>& xnext, RunningLinearisation<Nq>& lin) noexcept {
  const VectorQ<Nq> q = x.template head<kNq<Nq>>();
  const VectorQ<Nq> v = x.template tail<kNv<Nq>>();
  NodeDynamics<Nq> nd;
  robot.node_derivatives(q, v, u, nd, lin.kin);
  euler_step<Nq>(x, nd.a, dt, xnext);
  lin.B = nd.Minv;
#if defined(__AVX2__)
  // the same copies as below, a row of eight per register or pair of registers (the padding rows are the
  // zero lanes)
  detail::transpose_padded<kNq<Nq>>(nd.da_dq.data(), lin.At.data(), kNp);
  detail::transpose_padded<kNv<Nq>>(nd.da_dv.data(), lin.At.data() + kVOff, kNp);
  detail::transpose_padded<kNu<Nq>>(nd.Minv.data(), lin.Bt8.data(), 8);
#else
  lin.At.template topRows<kNq<Nq>>() = nd.da_dq.transpose();
  lin.At.template middleRows<kNv<Nq>>(kVOff) = nd.da_dv.transpose();
  zero_padding_rows<Nq>(lin.At);
  lin.Bt8.template topRows<kNu<Nq>>() = lin.B.transpose();
  zero_padding_rows<kNu<Nq>>(lin.Bt8);
#endif
  lin.kin_at = x;
}

template <int Nq>
double running_linearise_costs(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, double dt, const VectorX<Nq>& x,
                               const VectorU<Nq>& u, RunningLinearisation<Nq>& lin) noexcept {
  const VectorQ<Nq> q = x.template head<kNq<Nq>>();
  const VectorQ<Nq> v = x.template tail<kNv<Nq>>();
  detail::set_zero(lin.Lx);
  detail::set_zero(lin.Lxx);
  detail::set_zero(lin.Lu);
  detail::set_zero(lin.Lxu);
  detail::set_zero(lin.Luu);
  const CostNeeds n = detail::cost_needs<Nq>(costs, true);
  const Kinematics<Nq>* k = kinematics_at<Nq>(&lin, x);
  Kinematics<Nq> own;
  if (k == nullptr) {
    detail::kinematics_derivatives<Nq>(robot, n, q, v, own);
    k = &own;
  }
  detail::PaddedAcc<Nq> acc{lin.Lx, lin.Lxx, &lin.Lu, &lin.Lxu, &lin.Luu};
  return node_cost_derivatives<Nq>(costs, n, *k, x, &u, dt, acc);
}

template <int Nq>
double running_cost(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, double dt, const VectorX<Nq>& x,
                    const VectorU<Nq>& u, const RunningLinearisation<Nq>* lin) noexcept {
  const CostNeeds n = detail::cost_needs<Nq>(costs, true);
  const Kinematics<Nq>* k = kinematics_at<Nq>(lin, x);
  Kinematics<Nq> own;
  if (k == nullptr) {
    detail::kinematics_values<Nq>(robot, n, x.template head<kNq<Nq>>(), x.template tail<kNv<Nq>>(), own);
    k = &own;
  }
  return dt * node_cost_values<Nq>(costs, n, *k, x, &u);
}

template <int Nq>
double running_linearise(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, double dt, const VectorX<Nq>& x,
                         const VectorU<Nq>& u, VectorX<Nq>& xnext, RunningLinearisation<Nq>& lin) noexcept {
  running_linearise_dynamics(robot, dt, x, u, xnext, lin);
  return running_linearise_costs(robot, costs, dt, x, u, lin);
}

template <int Nq>
double terminal_linearise(const RobotModel<Nq>& robot, const NodeCosts<Nq>& costs, const VectorX<Nq>& x,
                          TerminalLinearisation& lin) noexcept {
  const VectorQ<Nq> q = x.template head<kNq<Nq>>();
  const VectorQ<Nq> v = x.template tail<kNv<Nq>>();
  detail::set_zero(lin.Lx);
  detail::set_zero(lin.Lxx);
  const CostNeeds n = detail::cost_needs<Nq>(costs, false);
  Kinematics<Nq> k;
  detail::kinematics_derivatives<Nq>(robot, n, q, v, k);
  detail::PaddedAcc<Nq> acc{lin.Lx, lin.Lxx, nullptr, nullptr, nullptr};
  return node_cost_derivatives<Nq>(costs, n, k, x, nullptr, 1.0, acc);
}

namespace {
template <int Nq>
void unpad_matrix(const MatrixP& p, MatrixX<Nq>& m) noexcept {
  for (int i = 0; i < kNx<Nq>; ++i)
    for (int j = 0; j < kNx<Nq>; ++j) m(i, j) = p(detail::pidx<Nq>(i), detail::pidx<Nq>(j));
}
template <int Nq>
void unpad_rows(const MatrixPU<Nq>& p, MatrixXU<Nq>& m) noexcept {
  for (int i = 0; i < kNx<Nq>; ++i) m.row(i) = p.row(detail::pidx<Nq>(i));
}
}  // namespace

template <int Nq>
void to_dense(const RunningLinearisation<Nq>& lin, double dt, DenseLinearisation<Nq>& out) noexcept {
  MatrixUX<Nq> A;
  for (int j = 0; j < kNx<Nq>; ++j) A.col(j) = lin.At.row(detail::pidx<Nq>(j)).transpose();
  out.Fx.setIdentity();
  out.Fx.template topRightCorner<kNq<Nq>, kNv<Nq>>().diagonal().array() += dt;
  out.Fx.template topRows<kNq<Nq>>() += dt * dt * A;
  out.Fx.template bottomRows<kNv<Nq>>() += dt * A;
  out.Fu.template topRows<kNq<Nq>>() = dt * dt * lin.B;
  out.Fu.template bottomRows<kNv<Nq>>() = dt * lin.B;
  unpad<Nq>(lin.Lx, out.Lx);
  out.Lu = lin.Lu;
  unpad_matrix<Nq>(lin.Lxx, out.Lxx);
  unpad_rows<Nq>(lin.Lxu, out.Lxu);
  out.Luu = lin.Luu;
}

template <int Nq>
void to_dense(const TerminalLinearisation& lin, DenseLinearisation<Nq>& out) noexcept {
  out.Fx.setZero();
  out.Fu.setZero();
  unpad<Nq>(lin.Lx, out.Lx);
  out.Lu.setZero();
  unpad_matrix<Nq>(lin.Lxx, out.Lxx);
  out.Lxu.setZero();
  out.Luu.setZero();
}

#define SOLVER_INSTANTIATE(Nq)                                                                                \
  template double running_calc(const RobotModel<Nq>&, const NodeCosts<Nq>&, double, const VectorX<Nq>&,       \
                               const VectorU<Nq>&, VectorX<Nq>&) noexcept;                                    \
  template double terminal_calc(const RobotModel<Nq>&, const NodeCosts<Nq>&, const VectorX<Nq>&) noexcept;   \
  template void running_linearise_dynamics(const RobotModel<Nq>&, double, const VectorX<Nq>&, const VectorU<Nq>&, \
                                           VectorX<Nq>&, RunningLinearisation<Nq>&) noexcept;                 \
  template double running_linearise_costs(const RobotModel<Nq>&, const NodeCosts<Nq>&, double, const VectorX<Nq>&, \
                                          const VectorU<Nq>&, RunningLinearisation<Nq>&) noexcept;            \
  template double running_cost(const RobotModel<Nq>&, const NodeCosts<Nq>&, double, const VectorX<Nq>&,       \
                               const VectorU<Nq>&, const RunningLinearisation<Nq>*) noexcept;                 \
  template double running_linearise(const RobotModel<Nq>&, const NodeCosts<Nq>&, double, const VectorX<Nq>&,  \
                                    const VectorU<Nq>&, VectorX<Nq>&, RunningLinearisation<Nq>&) noexcept;    \
  template double terminal_linearise(const RobotModel<Nq>&, const NodeCosts<Nq>&, const VectorX<Nq>&,         \
                                     TerminalLinearisation&) noexcept;                                        \
  template void to_dense(const RunningLinearisation<Nq>&, double, DenseLinearisation<Nq>&) noexcept;          \
  template void to_dense(const TerminalLinearisation&, DenseLinearisation<Nq>&) noexcept;
SOLVER_JOINT_COUNTS(SOLVER_INSTANTIATE)
#undef SOLVER_INSTANTIATE

}  // namespace solver::generic
