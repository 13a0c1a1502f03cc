// Private: the cost terms of costs.hpp as accumulation kernels in the padded layout.
// Each kernel adds s * (value, gradient, Gauss-Newton Hessian) of one term, s = weight * scale.
#pragma once

#include "solver/costs.hpp"

namespace solver::detail {

// What a node's terms need from the robot.
struct CostNeeds {
  bool position = false;  // p (value) / p, J (derivatives)
  bool velocity = false;  // vel / vel, dvel_dq, dvel_dv
  bool gravity = false;   // g / g, dg_dq (control_reg with gravity_q)
};
inline CostNeeds cost_needs(const NodeCosts& c, bool has_control) noexcept {
  CostNeeds n;
  n.position = c.ee_position_weight != 0.0;
  n.velocity = c.ee_velocity_weight != 0.0;
  n.gravity = has_control && c.control_weight != 0.0 && c.control_ref == ControlReference::GravityQ;
  return n;
}

using Kinematics = NodeKinematics;  // robot_model.hpp

inline void kinematics_values(const RobotModel& robot, const CostNeeds& n, const VectorQ& q, const VectorQ& v,
                              Kinematics& k) noexcept {
  if (n.velocity) {
    robot.ee_linear_velocity(q, v, k.p, k.vel);
  } else if (n.position) {
    robot.ee_position(q, k.p);
  }
  if (n.gravity) robot.gravity(q, k.g);
}

inline void kinematics_derivatives(const RobotModel& robot, const CostNeeds& n, const VectorQ& q,
                                   const VectorQ& v, Kinematics& k) noexcept {
  if (n.position || n.velocity) robot.ee_jacobian(q, k.p, k.J);
  if (n.velocity) robot.ee_linear_velocity_derivatives(q, v, k.vel, k.dvel_dq, k.dvel_dv);
  if (n.gravity) robot.gravity_derivatives(q, k.g, k.dg_dq);
}

// Padded index of state coordinate i (0..13).
constexpr int pidx(int i) noexcept { return i < kNq ? i : i + (kVOff - kNq); }

// ---- values -------------------------------------------------------------------------------------
inline double value_ee_position(const NodeCosts& c, const Kinematics& k) noexcept {
  return 0.5 * c.ee_position_weight * (k.p - c.ee_position_target).squaredNorm();
}
inline double value_ee_velocity(const NodeCosts& c, const Kinematics& k) noexcept {
  return 0.5 * c.ee_velocity_weight * k.vel.squaredNorm();
}
inline double value_state_reg(const NodeCosts& c, const VectorX& x) noexcept {
  return 0.5 * c.state_weight * (c.state_activation.array() * (x - c.state_ref).array().square()).sum();
}
inline void control_residual(const NodeCosts& c, const Kinematics& k, const VectorU& u, VectorU& r) noexcept {
  if (c.control_ref == ControlReference::GravityQ) {
    r = u - k.g;
  } else {
    r = u - c.control_ref_value;
  }
}
inline double value_control_reg(const NodeCosts& c, const Kinematics& k, const VectorU& u) noexcept {
  VectorU r;
  control_residual(c, k, u, r);
  return 0.5 * c.control_weight * r.squaredNorm();
}
inline void barrier_residual(const NodeCosts& c, const VectorX& x, VectorX& e) noexcept {
  e = (x - c.limits_upper).cwiseMax(0.0) + (x - c.limits_lower).cwiseMin(0.0);
}
inline double value_state_limits(const NodeCosts& c, const VectorX& x) noexcept {
  VectorX e;
  barrier_residual(c, x, e);
  return 0.5 * c.limits_weight * e.squaredNorm();
}

// ---- derivatives (accumulate s * ...) ------------------------------------------------------------
struct PaddedAcc {
  VectorP& Lx;
  MatrixP& Lxx;
  VectorU* Lu;    // nullptr on terminal nodes
  MatrixPU* Lxu;
  MatrixU* Luu;
};

inline double acc_ee_position(const NodeCosts& c, const Kinematics& k, double scale, PaddedAcc& a) noexcept {
  const double s = scale * c.ee_position_weight;
  const Vector3 r = k.p - c.ee_position_target;
  // J^T with a zero 8th row: the 8x7 products below vectorise (the padding row of Lxx stays zero).
  Eigen::Matrix<double, 8, 3> Jt8;
  Jt8.topRows<kNq>() = k.J.topRows<3>().transpose();
  Jt8.row(kNq).setZero();
  const Eigen::Matrix<double, 3, kNq> sJ = s * k.J.topRows<3>();
  Eigen::Matrix<double, 8, 1> g;
  g.noalias() = Jt8.lazyProduct(s * r);
  a.Lx.head<8>() += g;
  a.Lxx.topLeftCorner<8, kNq>().noalias() += Jt8.lazyProduct(sJ);
  return 0.5 * s * r.squaredNorm();
}

// The q-part of the ee_velocity residual Jacobian (exact, or Pinocchio's LWA convention, costs.hpp).
inline Matrix3Q velocity_residual_dq(const NodeCosts& c, const Kinematics& k, const VectorQ& v) noexcept {
  if (!c.ee_velocity_pinocchio_dq) return k.dvel_dq;
  const Vector3 w = k.J.bottomRows<3>() * v;
  Matrix3 W;
  W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  Matrix3Q Dq = k.dvel_dq;
  Dq.noalias() -= W * k.J.topRows<3>();
  return Dq;
}

inline double acc_ee_velocity(const NodeCosts& c, const Kinematics& k, const VectorQ& v, double scale,
                              PaddedAcc& a) noexcept {
  const double s = scale * c.ee_velocity_weight;
  // The residual's Jacobian D = [dvel/dq | dvel/dv] in the padded layout (columns 7 and 15 zero): one
  // 16x3x16 product for the Gauss-Newton term instead of four 7x3x7 blocks.
  Eigen::Matrix<double, kNp, 3> Dt = Eigen::Matrix<double, kNp, 3>::Zero();
  Dt.topRows<kNq>() = velocity_residual_dq(c, k, v).transpose();
  Dt.middleRows<kNv>(kVOff) = k.dvel_dv.transpose();
  const Eigen::Matrix<double, 3, kNp> sD = s * Dt.transpose();
  a.Lx.noalias() += Dt.lazyProduct(s * k.vel);
  a.Lxx.noalias() += Dt.lazyProduct(sD);
  return 0.5 * s * k.vel.squaredNorm();
}

inline double acc_state_reg(const NodeCosts& c, const VectorX& x, double scale, PaddedAcc& a) noexcept {
  const double s = scale * c.state_weight;
  const VectorX r = x - c.state_ref;
  const VectorX ar = c.state_activation.cwiseProduct(r);
  a.Lx.head<kNq>() += s * ar.head<kNq>();
  a.Lx.segment<kNv>(kVOff) += s * ar.tail<kNv>();
  a.Lxx.diagonal().head<kNq>() += s * c.state_activation.head<kNq>();
  a.Lxx.diagonal().segment<kNv>(kVOff) += s * c.state_activation.tail<kNv>();
  return 0.5 * s * ar.dot(r);
}

inline double acc_control_reg(const NodeCosts& c, const Kinematics& k, const VectorU& u, double scale,
                              PaddedAcc& a) noexcept {
  const double s = scale * c.control_weight;
  VectorU r;
  control_residual(c, k, u, r);
  *a.Lu += s * r;
  a.Luu->diagonal().array() += s;
  if (c.control_ref == ControlReference::GravityQ) {
    // R = [-dg/dq, 0 | I]:  Lq = -s dg^T r,  Lqq = s dg^T dg,  Lqu = -s dg^T; dg^T with a zero 8th row so
    // that the 8x7 products vectorise (the padding row stays zero).
    Eigen::Matrix<double, 8, kNq> dgt8;
    dgt8.topRows<kNq>() = k.dg_dq.transpose();
    dgt8.row(kNq).setZero();
    const MatrixQ sdg = s * k.dg_dq;
    a.Lx.head<8>().noalias() -= dgt8.lazyProduct(s * r);
    a.Lxx.topLeftCorner<8, kNq>().noalias() += dgt8.lazyProduct(sdg);
    a.Lxu->topRows<8>() -= s * dgt8;
  }
  return 0.5 * s * r.squaredNorm();
}

inline double acc_state_limits(const NodeCosts& c, const VectorX& x, double scale, PaddedAcc& a) noexcept {
  const double s = scale * c.limits_weight;
  double value = 0.0;
  for (int i = 0; i < kNx; ++i) {
    const double lo = x(i) - c.limits_lower(i);
    const double hi = x(i) - c.limits_upper(i);
    const double e = (hi > 0.0 ? hi : 0.0) + (lo < 0.0 ? lo : 0.0);
    // Crocoddyl's ActivationModelQuadraticBarrier: Arr = (r - lb <= 0) + (r - ub >= 0).
    const double arr = (lo <= 0.0 ? 1.0 : 0.0) + (hi >= 0.0 ? 1.0 : 0.0);
    const int j = pidx(i);
    a.Lx(j) += s * e;
    a.Lxx(j, j) += s * arr;
    value += e * e;
  }
  return 0.5 * s * value;
}

}  // namespace solver::detail
