// Node values and linearisations (see node.hpp for the maths).
#include "solver/node.hpp"

#include "cost_kernels.hpp"

namespace solver {

using detail::CostNeeds;
using detail::Kinematics;

namespace {

double node_cost_values(const NodeCosts& c, const CostNeeds& n, const Kinematics& k, const VectorX& x,
                        const VectorU* u) noexcept {
  double l = 0.0;
  if (n.position) l += detail::value_ee_position(c, k);
  if (n.velocity) l += detail::value_ee_velocity(c, k);
  if (c.state_weight != 0.0) l += detail::value_state_reg(c, x);
  if (u != nullptr && c.control_weight != 0.0) l += detail::value_control_reg(c, k, *u);
  if (c.limits_weight != 0.0) l += detail::value_state_limits(c, x);
  return l;
}

double node_cost_derivatives(const NodeCosts& c, const CostNeeds& n, const Kinematics& k, const VectorX& x,
                             const VectorU* u, double scale, detail::PaddedAcc& acc) noexcept {
  double l = 0.0;
  if (n.position) l += detail::acc_ee_position(c, k, scale, acc);
  if (n.velocity) l += detail::acc_ee_velocity(c, k, x.tail<kNv>(), scale, acc);
  if (c.state_weight != 0.0) l += detail::acc_state_reg(c, x, scale, acc);
  if (u != nullptr && c.control_weight != 0.0) l += detail::acc_control_reg(c, k, *u, scale, acc);
  if (c.limits_weight != 0.0) l += detail::acc_state_limits(c, x, scale, acc);
  return l;
}

inline void euler_step(const VectorX& x, const VectorQ& a, double dt, VectorX& xnext) noexcept {
  xnext.tail<kNv>() = x.tail<kNv>() + dt * a;
  xnext.head<kNq>() = x.head<kNq>() + dt * xnext.tail<kNv>();
}

// lin.kin, if it was computed at exactly this state (same numbers, so the same kinematics).
const Kinematics* kinematics_at(const RunningLinearisation* lin, const VectorX& x) noexcept {
  return lin != nullptr && (lin->kin_at.array() == x.array()).all() ? &lin->kin : nullptr;
}

}  // namespace

double running_calc(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                    const VectorU& u, VectorX& xnext) noexcept {
  const VectorQ q = x.head<kNq>();
  const VectorQ v = x.tail<kNv>();
  VectorQ a;
  robot.forward_dynamics(q, v, u, a);
  const CostNeeds n = detail::cost_needs(costs, true);
  Kinematics k;
  detail::kinematics_values(robot, n, q, v, k);
  const double l = node_cost_values(costs, n, k, x, &u);
  euler_step(x, a, dt, xnext);
  return dt * l;
}

double terminal_calc(const RobotModel& robot, const NodeCosts& costs, const VectorX& x) noexcept {
  const VectorQ q = x.head<kNq>();
  const VectorQ v = x.tail<kNv>();
  const CostNeeds n = detail::cost_needs(costs, false);
  Kinematics k;
  detail::kinematics_values(robot, n, q, v, k);
  return node_cost_values(costs, n, k, x, nullptr);
}

void running_linearise_dynamics(const RobotModel& robot, double dt, const VectorX& x, const VectorU& u,
                                VectorX& xnext, RunningLinearisation& lin) noexcept {
  const VectorQ q = x.head<kNq>();
  const VectorQ v = x.tail<kNv>();
  NodeDynamics nd;
  robot.node_derivatives(q, v, u, nd, lin.kin);
  euler_step(x, nd.a, dt, xnext);
  lin.B = nd.Minv;
  lin.At.topRows<kNq>() = nd.da_dq.transpose();
  lin.At.row(kNq).setZero();
  lin.At.middleRows<kNv>(kVOff) = nd.da_dv.transpose();
  lin.At.row(kNp - 1).setZero();
  lin.Bt8.topRows<kNu>() = lin.B.transpose();
  lin.Bt8.row(kNu).setZero();
  lin.kin_at = x;
}

double running_linearise_costs(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                               const VectorU& u, RunningLinearisation& lin) noexcept {
  const VectorQ q = x.head<kNq>();
  const VectorQ v = x.tail<kNv>();
  lin.Lx.setZero();
  lin.Lxx.setZero();
  lin.Lu.setZero();
  lin.Lxu.setZero();
  lin.Luu.setZero();
  const CostNeeds n = detail::cost_needs(costs, true);
  const Kinematics* k = kinematics_at(&lin, x);
  Kinematics own;
  if (k == nullptr) {
    detail::kinematics_derivatives(robot, n, q, v, own);
    k = &own;
  }
  detail::PaddedAcc acc{lin.Lx, lin.Lxx, &lin.Lu, &lin.Lxu, &lin.Luu};
  return node_cost_derivatives(costs, n, *k, x, &u, dt, acc);
}

double running_cost(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                    const VectorU& u, const RunningLinearisation* lin) noexcept {
  const CostNeeds n = detail::cost_needs(costs, true);
  const Kinematics* k = kinematics_at(lin, x);
  Kinematics own;
  if (k == nullptr) {
    detail::kinematics_values(robot, n, x.head<kNq>(), x.tail<kNv>(), own);
    k = &own;
  }
  return dt * node_cost_values(costs, n, *k, x, &u);
}

double running_linearise(const RobotModel& robot, const NodeCosts& costs, double dt, const VectorX& x,
                         const VectorU& u, VectorX& xnext, RunningLinearisation& lin) noexcept {
  running_linearise_dynamics(robot, dt, x, u, xnext, lin);
  return running_linearise_costs(robot, costs, dt, x, u, lin);
}

double terminal_linearise(const RobotModel& robot, const NodeCosts& costs, const VectorX& x,
                          TerminalLinearisation& lin) noexcept {
  const VectorQ q = x.head<kNq>();
  const VectorQ v = x.tail<kNv>();
  lin.Lx.setZero();
  lin.Lxx.setZero();
  const CostNeeds n = detail::cost_needs(costs, false);
  Kinematics k;
  detail::kinematics_derivatives(robot, n, q, v, k);
  detail::PaddedAcc acc{lin.Lx, lin.Lxx, nullptr, nullptr, nullptr};
  return node_cost_derivatives(costs, n, k, x, nullptr, 1.0, acc);
}

namespace {
void unpad_matrix(const MatrixP& p, MatrixX& m) noexcept {
  for (int i = 0; i < kNx; ++i)
    for (int j = 0; j < kNx; ++j) m(i, j) = p(detail::pidx(i), detail::pidx(j));
}
void unpad_rows(const MatrixPU& p, MatrixXU& m) noexcept {
  for (int i = 0; i < kNx; ++i) m.row(i) = p.row(detail::pidx(i));
}
}  // namespace

void to_dense(const RunningLinearisation& lin, double dt, DenseLinearisation& out) noexcept {
  MatrixUX A;
  for (int j = 0; j < kNx; ++j) A.col(j) = lin.At.row(detail::pidx(j)).transpose();
  out.Fx.setIdentity();
  out.Fx.topRightCorner<kNq, kNv>().diagonal().array() += dt;
  out.Fx.topRows<kNq>() += dt * dt * A;
  out.Fx.bottomRows<kNv>() += dt * A;
  out.Fu.topRows<kNq>() = dt * dt * lin.B;
  out.Fu.bottomRows<kNv>() = dt * lin.B;
  unpad(lin.Lx, out.Lx);
  out.Lu = lin.Lu;
  unpad_matrix(lin.Lxx, out.Lxx);
  unpad_rows(lin.Lxu, out.Lxu);
  out.Luu = lin.Luu;
}

void to_dense(const TerminalLinearisation& lin, DenseLinearisation& out) noexcept {
  out.Fx.setZero();
  out.Fu.setZero();
  unpad(lin.Lx, out.Lx);
  out.Lu.setZero();
  unpad_matrix(lin.Lxx, out.Lxx);
  out.Lxu.setZero();
  out.Luu.setZero();
}

}  // namespace solver
