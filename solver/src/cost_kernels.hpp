// Private: the cost terms of costs.hpp as accumulation kernels in the padded layout.
// Each kernel adds s * (value, gradient, Gauss-Newton Hessian) of one term, s = weight * scale.
#pragma once

#include "solver/costs.hpp"

#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace solver::generic::detail {

// Sets the n doubles at p to zero with whole-register stores, unrolled: written as a loop (Eigen's
// setZero), the compiler makes a memset of it and expands that as `rep stos`, whose start-up is tens of
// cycles per call (most of a node's cost linearisation when it zeroes five matrices).
template <int n>
[[gnu::always_inline]] inline void zero_fill(double* p) noexcept {
#if defined(__AVX512F__)
  constexpr int w = 8;
  const __m512d z = _mm512_setzero_pd();
#pragma GCC unroll 64
  for (int i = 0; i + w <= n; i += w) _mm512_storeu_pd(p + i, z);
#elif defined(__AVX__)
  constexpr int w = 4;
  const __m256d z = _mm256_setzero_pd();
#pragma GCC unroll 64
  for (int i = 0; i + w <= n; i += w) _mm256_storeu_pd(p + i, z);
#else
  constexpr int w = 1;
#endif
#pragma GCC unroll 8
  for (int i = n - n % w; i < n; ++i) p[i] = 0.0;
}
template <class Fixed>
[[gnu::always_inline]] inline void set_zero(Fixed& m) noexcept {
  zero_fill<Fixed::SizeAtCompileTime>(m.data());
}

// What a node's terms need from the robot.
struct CostNeeds {
  bool position = false;  // p (value) / p, J (derivatives)
  bool velocity = false;  // vel / vel, dvel_dq, dvel_dv
  bool gravity = false;   // g / g, dg_dq (control_reg with gravity_q)
};
template <int Nq>
inline CostNeeds cost_needs(const NodeCosts<Nq>& c, bool has_control) noexcept {
  CostNeeds n;
  n.position = c.ee_position_weight != 0.0;
  n.velocity = c.ee_velocity_weight != 0.0;
  n.gravity = has_control && c.control_weight != 0.0 && c.control_ref == ControlReference::GravityQ;
  return n;
}

template <int Nq>
using Kinematics = NodeKinematics<Nq>;  // robot_model.hpp

template <int Nq>
inline void kinematics_values(const RobotModel<Nq>& robot, const CostNeeds& n, const VectorQ<Nq>& q, const VectorQ<Nq>& v,
                              Kinematics<Nq>& k) noexcept {
  if (n.velocity) {
    robot.ee_linear_velocity(q, v, k.p, k.vel);
  } else if (n.position) {
    robot.ee_position(q, k.p);
  }
  if (n.gravity) robot.gravity(q, k.g);
}

template <int Nq>
inline void kinematics_derivatives(const RobotModel<Nq>& robot, const CostNeeds& n, const VectorQ<Nq>& q,
                                   const VectorQ<Nq>& v, Kinematics<Nq>& k) noexcept {
  if (n.position || n.velocity) robot.ee_jacobian(q, k.p, k.J);
  if (n.velocity) robot.ee_linear_velocity_derivatives(q, v, k.vel, k.dvel_dq, k.dvel_dv);
  if (n.gravity) robot.gravity_derivatives(q, k.g, k.dg_dq);
}

// Padded index of state coordinate i (0..13).
template <int Nq>
constexpr int pidx(int i) noexcept { return i < kNq<Nq> ? i : i + (kVOff - kNq<Nq>); }

// ---- values -------------------------------------------------------------------------------------
template <int Nq>
inline double value_ee_position(const NodeCosts<Nq>& c, const Kinematics<Nq>& k) noexcept {
  return 0.5 * c.ee_position_weight * (k.p - c.ee_position_target).squaredNorm();
}
template <int Nq>
inline double value_ee_velocity(const NodeCosts<Nq>& c, const Kinematics<Nq>& k) noexcept {
  return 0.5 * c.ee_velocity_weight * k.vel.squaredNorm();
}
template <int Nq>
inline double value_state_reg(const NodeCosts<Nq>& c, const VectorX<Nq>& x) noexcept {
  return 0.5 * c.state_weight * (c.state_activation.array() * (x - c.state_ref).array().square()).sum();
}
template <int Nq>
inline void control_residual(const NodeCosts<Nq>& c, const Kinematics<Nq>& k, const VectorU<Nq>& u, VectorU<Nq>& r) noexcept {
  if (c.control_ref == ControlReference::GravityQ) {
    r = u - k.g;
  } else {
    r = u - c.control_ref_value;
  }
}
template <int Nq>
inline double value_control_reg(const NodeCosts<Nq>& c, const Kinematics<Nq>& k, const VectorU<Nq>& u) noexcept {
  VectorU<Nq> r;
  control_residual<Nq>(c, k, u, r);
  return 0.5 * c.control_weight * r.squaredNorm();
}
template <int Nq>
inline void barrier_residual(const NodeCosts<Nq>& c, const VectorX<Nq>& x, VectorX<Nq>& e) noexcept {
  e = (x - c.limits_upper).cwiseMax(0.0) + (x - c.limits_lower).cwiseMin(0.0);
}
template <int Nq>
inline double value_state_limits(const NodeCosts<Nq>& c, const VectorX<Nq>& x) noexcept {
  VectorX<Nq> e;
  barrier_residual<Nq>(c, x, e);
  return 0.5 * c.limits_weight * e.squaredNorm();
}

// ---- derivatives (accumulate s * ...) ------------------------------------------------------------
template <int Nq>
struct PaddedAcc {
  VectorP& Lx;
  MatrixP& Lxx;
  VectorU<Nq>* Lu;    // nullptr on terminal nodes
  MatrixPU<Nq>* Lxu;
  MatrixU<Nq>* Luu;
};

template <int Nq>
inline double acc_ee_position(const NodeCosts<Nq>& c, const Kinematics<Nq>& k, double scale, PaddedAcc<Nq>& a) noexcept {
  const double s = scale * c.ee_position_weight;
  const Vector3 r = k.p - c.ee_position_target;
  // J^T with zero rows up to 8: the 8xN products below vectorise (the padding rows of Lxx stay zero).
  Eigen::Matrix<double, 8, 3> Jt8;
  Jt8.template topRows<kNq<Nq>>() = k.J.template topRows<3>().transpose();
  zero_padding_rows<kNq<Nq>>(Jt8);
  const Eigen::Matrix<double, 3, kNq<Nq>> sJ = s * k.J.template topRows<3>();
  Eigen::Matrix<double, 8, 1> g;
  g.noalias() = Jt8.lazyProduct(s * r);
  a.Lx.template head<8>() += g;
  a.Lxx.template topLeftCorner<8, kNq<Nq>>().noalias() += Jt8.lazyProduct(sJ);
  return 0.5 * s * r.squaredNorm();
}

// The q-part of the ee_velocity residual Jacobian (exact, or Pinocchio's LWA convention, costs.hpp).
template <int Nq>
inline Matrix3Q<Nq> velocity_residual_dq(const NodeCosts<Nq>& c, const Kinematics<Nq>& k, const VectorQ<Nq>& v) noexcept {
  if (!c.ee_velocity_pinocchio_dq) return k.dvel_dq;
  const Vector3 w = k.J.template bottomRows<3>() * v;
  Matrix3 W;
  W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  Matrix3Q<Nq> Dq = k.dvel_dq;
  Dq.noalias() -= W * k.J.template topRows<3>();
  return Dq;
}

template <int Nq>
inline double acc_ee_velocity(const NodeCosts<Nq>& c, const Kinematics<Nq>& k, const VectorQ<Nq>& v, double scale,
                              PaddedAcc<Nq>& a) noexcept {
  const double s = scale * c.ee_velocity_weight;
  // The residual's Jacobian D = [dvel/dq | dvel/dv] in the padded layout (the padding columns zero): one
  // 16x3x16 product for the Gauss-Newton term instead of four 7x3x7 blocks.
  Eigen::Matrix<double, kNp, 3> Dt;
  set_zero(Dt);
  Dt.template topRows<kNq<Nq>>() = velocity_residual_dq<Nq>(c, k, v).transpose();
  Dt.template middleRows<kNv<Nq>>(kVOff) = k.dvel_dv.transpose();
  const Eigen::Matrix<double, 3, kNp> sD = s * Dt.transpose();
  a.Lx.noalias() += Dt.lazyProduct(s * k.vel);
  a.Lxx.noalias() += Dt.lazyProduct(sD);
  return 0.5 * s * k.vel.squaredNorm();
}

template <int Nq>
inline double acc_state_reg(const NodeCosts<Nq>& c, const VectorX<Nq>& x, double scale, PaddedAcc<Nq>& a) noexcept {
  const double s = scale * c.state_weight;
  const VectorX<Nq> r = x - c.state_ref;
  const VectorX<Nq> ar = c.state_activation.cwiseProduct(r);
  a.Lx.template head<kNq<Nq>>() += s * ar.template head<kNq<Nq>>();
  a.Lx.template segment<kNv<Nq>>(kVOff) += s * ar.template tail<kNv<Nq>>();
  a.Lxx.diagonal().template head<kNq<Nq>>() += s * c.state_activation.template head<kNq<Nq>>();
  a.Lxx.diagonal().template segment<kNv<Nq>>(kVOff) += s * c.state_activation.template tail<kNv<Nq>>();
  return 0.5 * s * ar.dot(r);
}

template <int Nq>
inline double acc_control_reg(const NodeCosts<Nq>& c, const Kinematics<Nq>& k, const VectorU<Nq>& u, double scale,
                              PaddedAcc<Nq>& a) noexcept {
  const double s = scale * c.control_weight;
  VectorU<Nq> r;
  control_residual<Nq>(c, k, u, r);
  *a.Lu += s * r;
  a.Luu->diagonal().array() += s;
  if (c.control_ref == ControlReference::GravityQ) {
    // R = [-dg/dq, 0 | I]:  Lq = -s dg^T r,  Lqq = s dg^T dg,  Lqu = -s dg^T; dg^T with zero rows up to 8 so
    // that the 8x7 products vectorise (the padding row stays zero).
    Eigen::Matrix<double, 8, kNq<Nq>> dgt8;
    dgt8.template topRows<kNq<Nq>>() = k.dg_dq.transpose();
    zero_padding_rows<kNq<Nq>>(dgt8);
    const MatrixQ<Nq> sdg = s * k.dg_dq;
    a.Lx.template head<8>().noalias() -= dgt8.lazyProduct(s * r);
    a.Lxx.template topLeftCorner<8, kNq<Nq>>().noalias() += dgt8.lazyProduct(sdg);
    a.Lxu->template topRows<8>() -= s * dgt8;
  }
  return 0.5 * s * r.squaredNorm();
}

template <int Nq>
inline double acc_state_limits(const NodeCosts<Nq>& c, const VectorX<Nq>& x, double scale, PaddedAcc<Nq>& a) noexcept {
  const double s = scale * c.limits_weight;
  double value = 0.0;
  for (int i = 0; i < kNx<Nq>; ++i) {
    const double lo = x(i) - c.limits_lower(i);
    const double hi = x(i) - c.limits_upper(i);
    const double e = (hi > 0.0 ? hi : 0.0) + (lo < 0.0 ? lo : 0.0);
    // Crocoddyl's ActivationModelQuadraticBarrier: Arr = (r - lb <= 0) + (r - ub >= 0).
    const double arr = (lo <= 0.0 ? 1.0 : 0.0) + (hi >= 0.0 ? 1.0 : 0.0);
    const int j = pidx<Nq>(i);
    a.Lx(j) += s * e;
    a.Lxx(j, j) += s * arr;
    value += e * e;
  }
  return 0.5 * s * value;
}

}  // namespace solver::generic::detail
