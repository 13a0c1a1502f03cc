// Robot-independent checks of a generated dynamics library: every analytic derivative against
// central finite differences, and the identities rigid-body dynamics must satisfy.
// Used for the iiwa14 and for the test robot (a different URDF through the same generator).
#pragma once

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

namespace dyncheck {

// The routines of one generated robot namespace, as noexcept function pointers.
template <int N, int NF>
struct Api {
  using VQ = Eigen::Matrix<double, N, 1>;
  using MQ = Eigen::Matrix<double, N, N>;
  using M3Q = Eigen::Matrix<double, 3, N>;
  using M6Q = Eigen::Matrix<double, 6, N>;
  using R = Eigen::Matrix3d;
  using P = Eigen::Vector3d;
  std::function<void(const VQ&, R&, P&)> ee_placement;
  std::function<void(const VQ&, M6Q&)> ee_jacobian;
  std::function<void(const VQ&, const VQ&, P&, M3Q&, M3Q&)> ee_velocity_derivatives;
  std::function<void(const VQ&, const VQ&, const VQ&, VQ&)> rnea;
  std::function<void(const VQ&, const VQ&, VQ&)> nle;
  std::function<void(const VQ&, VQ&)> gravity;
  std::function<void(const VQ&, MQ&)> crba;
  std::function<void(const VQ&, MQ&)> minv;
  std::function<void(const VQ&, const VQ&, const VQ&, VQ&)> aba;
  std::function<void(const VQ&, const VQ&, const VQ&, MQ&, MQ&)> rnea_derivatives;
  std::function<void(const VQ&, VQ&, MQ&)> gravity_derivatives;
  std::function<void(const VQ&, const VQ&, const VQ&, VQ&, MQ&, MQ&, MQ&)> aba_derivatives;
  // node_derivatives, its NodeData copied into a robot-independent struct.
  struct Node {
    VQ ddq, g;
    MQ dddq_dq, dddq_dv, Minv, dg_dq;
    R ee_rotation;
    P ee_position, ee_linear_velocity;
    M6Q ee_jacobian;
    M3Q ee_dvel_dq, ee_dvel_dv;
  };
  std::function<void(const VQ&, const VQ&, const VQ&, Node&)> node_derivatives;
  std::array<double, N> lower, upper;
};

template <int N>
struct Sample {
  Eigen::Matrix<double, N, 1> q, v, a, tau;
};

// Random states: q within the limits (or [-pi, pi] where unbounded), v in [-2, 2], a in [-5, 5], tau in [-20, 20].
template <int N, int NF>
std::vector<Sample<N>> samples(const Api<N, NF>& api, int count, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<Sample<N>> out(static_cast<size_t>(count));
  for (auto& s : out) {
    for (int i = 0; i < N; ++i) {
      const double lo = std::isfinite(api.lower[static_cast<size_t>(i)]) ? api.lower[static_cast<size_t>(i)] : -M_PI;
      const double hi = std::isfinite(api.upper[static_cast<size_t>(i)]) ? api.upper[static_cast<size_t>(i)] : M_PI;
      s.q[i] = lo + (hi - lo) * u(rng);
      s.v[i] = -2.0 + 4.0 * u(rng);
      s.a[i] = -5.0 + 10.0 * u(rng);
      s.tau[i] = -20.0 + 40.0 * u(rng);
    }
  }
  return out;
}

// Fourth-order central difference of f: R^N -> R^m at x along each coordinate:
// (-f(x+2h) + 8 f(x+h) - 8 f(x-h) + f(x-2h)) / 12h; truncation O(h^4), round-off O(eps/h).
template <int N, class F>
Eigen::MatrixXd central_difference(F f, const Eigen::Matrix<double, N, 1>& x, double h = 1e-4) {
  Eigen::MatrixXd J;
  for (int j = 0; j < N; ++j) {
    const auto at = [&](double d) {
      Eigen::Matrix<double, N, 1> y = x;
      y[j] += d;
      return Eigen::VectorXd(f(y));
    };
    const Eigen::VectorXd d = (-at(2 * h) + 8.0 * at(h) - 8.0 * at(-h) + at(-2 * h)) / (12.0 * h);
    if (j == 0) J.resize(d.size(), N);
    J.col(j) = d;
  }
  return J;
}

// The same for a scalar function of one variable.
template <class F>
double derivative(F f, double h = 1e-4) {
  return (-f(2 * h) + 8.0 * f(h) - 8.0 * f(-h) + f(-2 * h)) / (12.0 * h);
}

// max_ij |A - B| / max(1, |B_ij|)
inline double rel_error(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return ((A - B).array().abs() / B.array().abs().max(1.0)).maxCoeff();
}

// max_ij |A - B| / max(1, max_ij |B_ij|): the measure for finite differences, whose round-off
// error scales with the size of the function's values, not with each entry.
inline double fd_error(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B) {
  return (A - B).cwiseAbs().maxCoeff() / std::max(1.0, B.cwiseAbs().maxCoeff());
}

inline Eigen::Vector3d vee(const Eigen::Matrix3d& S) {
  return Eigen::Vector3d(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1)) * 0.5;
}

// Fourth-order differences, h = 1e-4: truncation ~1e-14, round-off ~1e-12 |f|.
inline constexpr double kFiniteDifferenceTolerance = 1e-8;

// drnea/dq and drnea/dv at one sample.
template <int N, int NF>
void check_rnea_derivatives(const Api<N, NF>& api, const Sample<N>& s) {
  using VQ = typename Api<N, NF>::VQ;
  using MQ = typename Api<N, NF>::MQ;
  const double tol = kFiniteDifferenceTolerance;
  MQ dq, dv;
  api.rnea_derivatives(s.q, s.v, s.a, dq, dv);
  const auto rnea_q = [&](const VQ& q) { VQ t; api.rnea(q, s.v, s.a, t); return Eigen::VectorXd(t); };
  const auto rnea_v = [&](const VQ& v) { VQ t; api.rnea(s.q, v, s.a, t); return Eigen::VectorXd(t); };
  EXPECT_LT(fd_error(dq, central_difference<N>(rnea_q, s.q)), tol) << "drnea/dq";
  EXPECT_LT(fd_error(dv, central_difference<N>(rnea_v, s.v)), tol) << "drnea/dv";
}

// daba/dq, daba/dv and daba/dtau (= Minv) at one sample.
template <int N, int NF>
void check_aba_derivatives(const Api<N, NF>& api, const Sample<N>& s) {
  using VQ = typename Api<N, NF>::VQ;
  using MQ = typename Api<N, NF>::MQ;
  const double tol = kFiniteDifferenceTolerance;
  VQ ddq;
  MQ dq, dv, Minv;
  api.aba_derivatives(s.q, s.v, s.tau, ddq, dq, dv, Minv);
  const auto aba_q = [&](const VQ& q) { VQ t; api.aba(q, s.v, s.tau, t); return Eigen::VectorXd(t); };
  const auto aba_v = [&](const VQ& v) { VQ t; api.aba(s.q, v, s.tau, t); return Eigen::VectorXd(t); };
  const auto aba_u = [&](const VQ& u) { VQ t; api.aba(s.q, s.v, u, t); return Eigen::VectorXd(t); };
  EXPECT_LT(fd_error(dq, central_difference<N>(aba_q, s.q)), tol) << "daba/dq";
  EXPECT_LT(fd_error(dv, central_difference<N>(aba_v, s.v)), tol) << "daba/dv";
  EXPECT_LT(fd_error(Minv, central_difference<N>(aba_u, s.tau)), tol) << "daba/dtau";
}

// dg/dq at one sample.
template <int N, int NF>
void check_gravity_derivatives(const Api<N, NF>& api, const Sample<N>& s) {
  using VQ = typename Api<N, NF>::VQ;
  using MQ = typename Api<N, NF>::MQ;
  VQ g;
  MQ dg;
  api.gravity_derivatives(s.q, g, dg);
  const auto grav = [&](const VQ& q) { VQ t; api.gravity(q, t); return Eigen::VectorXd(t); };
  EXPECT_LT(fd_error(dg, central_difference<N>(grav, s.q)), kFiniteDifferenceTolerance) << "dg/dq";
}

// The end effector's linear velocity: d v_ee / dq and d v_ee / dv at one sample.
template <int N, int NF>
void check_ee_velocity_derivatives(const Api<N, NF>& api, const Sample<N>& s) {
  using VQ = typename Api<N, NF>::VQ;
  using M3Q = typename Api<N, NF>::M3Q;
  const double tol = kFiniteDifferenceTolerance;
  Eigen::Vector3d vel;
  M3Q vq, vv;
  api.ee_velocity_derivatives(s.q, s.v, vel, vq, vv);
  const auto ee_vel_q = [&](const VQ& q) {
    Eigen::Vector3d x;
    M3Q a, b;
    api.ee_velocity_derivatives(q, s.v, x, a, b);
    return Eigen::VectorXd(x);
  };
  const auto ee_vel_v = [&](const VQ& v) {
    Eigen::Vector3d x;
    M3Q a, b;
    api.ee_velocity_derivatives(s.q, v, x, a, b);
    return Eigen::VectorXd(x);
  };
  EXPECT_LT(fd_error(vq, central_difference<N>(ee_vel_q, s.q)), tol) << "d v_ee / dq";
  EXPECT_LT(fd_error(vv, central_difference<N>(ee_vel_v, s.v)), tol) << "d v_ee / dv";
}

// The Jacobian against the placement at one sample: linear rows = d p / dq, angular rows =
// vee(dR/dq_j R^T).
template <int N, int NF>
void check_ee_jacobian(const Api<N, NF>& api, const Sample<N>& s) {
  using VQ = typename Api<N, NF>::VQ;
  const double tol = kFiniteDifferenceTolerance;
  typename Api<N, NF>::M6Q J;
  api.ee_jacobian(s.q, J);
  const auto pos = [&](const VQ& q) {
    Eigen::Matrix3d R;
    Eigen::Vector3d p;
    api.ee_placement(q, R, p);
    return Eigen::VectorXd(p);
  };
  EXPECT_LT(fd_error(J.template topRows<3>(), central_difference<N>(pos, s.q)), tol) << "J linear";
  Eigen::Matrix3d R0;
  Eigen::Vector3d p0;
  api.ee_placement(s.q, R0, p0);
  for (int j = 0; j < N; ++j) {
    // angular velocity of column j: vee(dR/dq_j R^T)
    Eigen::Matrix3d dR = Eigen::Matrix3d::Zero();
    const double h = 1e-4;
    const double c[4] = {-1.0, 8.0, -8.0, 1.0}, d[4] = {2 * h, h, -h, -2 * h};
    for (int k = 0; k < 4; ++k) {
      VQ qk = s.q;
      qk[j] += d[k];
      Eigen::Matrix3d Rk;
      Eigen::Vector3d pk;
      api.ee_placement(qk, Rk, pk);
      dR += c[k] * Rk / (12.0 * h);
    }
    const Eigen::Vector3d w = vee(dR * R0.transpose());
    EXPECT_LT(fd_error(J.col(j).template tail<3>(), w), tol) << "J angular, column " << j;
  }
}

// The velocity derivative's d/dv is the linear Jacobian, and v_ee = J_lin v, at one sample.
template <int N, int NF>
void check_ee_velocity_is_linear_jacobian_times_v(const Api<N, NF>& api, const Sample<N>& s) {
  Eigen::Vector3d vel;
  typename Api<N, NF>::M3Q vq, vv;
  api.ee_velocity_derivatives(s.q, s.v, vel, vq, vv);
  typename Api<N, NF>::M6Q J;
  api.ee_jacobian(s.q, J);
  EXPECT_LT(rel_error(vv, J.template topRows<3>()), 1e-12);
  EXPECT_LT(rel_error(vel, J.template topRows<3>() * s.v), 1e-12);
}

// Every analytic derivative against central finite differences, at 8 random samples.
template <int N, int NF>
void check_derivatives_against_finite_differences(const Api<N, NF>& api, unsigned seed) {
  for (const auto& s : samples(api, 8, seed)) {
    check_rnea_derivatives(api, s);
    check_aba_derivatives(api, s);
    check_gravity_derivatives(api, s);
    check_ee_velocity_derivatives(api, s);
    check_ee_jacobian(api, s);
    check_ee_velocity_is_linear_jacobian_times_v(api, s);
  }
}

// The fused node routine: every member equals the separate routine's output (to 1e-12, rounding of a
// different summation order), and its own derivatives match finite differences of its own values.
template <int N, int NF>
void check_node_pass(const Api<N, NF>& api, unsigned seed) {
  using A = Api<N, NF>;
  using VQ = typename A::VQ;
  using MQ = typename A::MQ;
  const double tol = 1e-8;
  for (const auto& s : samples(api, 8, seed)) {
    typename A::Node nd;
    api.node_derivatives(s.q, s.v, s.tau, nd);
    VQ ddq, g;
    MQ dq, dv, Minv, dg;
    api.aba_derivatives(s.q, s.v, s.tau, ddq, dq, dv, Minv);
    EXPECT_LT(rel_error(nd.ddq, ddq), 1e-12) << "ddq";
    EXPECT_LT(rel_error(nd.dddq_dq, dq), 1e-12) << "d ddq / dq";
    EXPECT_LT(rel_error(nd.dddq_dv, dv), 1e-12) << "d ddq / dv";
    EXPECT_LT(rel_error(nd.Minv, Minv), 1e-12) << "Minv";
    EXPECT_EQ((nd.Minv - nd.Minv.transpose()).cwiseAbs().maxCoeff(), 0.0) << "Minv symmetric";
    api.gravity_derivatives(s.q, g, dg);
    EXPECT_LT(rel_error(nd.g, g), 1e-12) << "g";
    EXPECT_LT(rel_error(nd.dg_dq, dg), 1e-12) << "dg/dq";
    typename A::R R;
    typename A::P p, vel;
    api.ee_placement(s.q, R, p);
    EXPECT_LT(rel_error(nd.ee_position, p), 1e-12) << "ee position";
    EXPECT_LT(rel_error(nd.ee_rotation, R), 1e-12) << "ee rotation";
    typename A::M6Q J;
    api.ee_jacobian(s.q, J);
    EXPECT_LT(rel_error(nd.ee_jacobian, J), 1e-12) << "ee Jacobian";
    typename A::M3Q vq, vv;
    api.ee_velocity_derivatives(s.q, s.v, vel, vq, vv);
    EXPECT_LT(rel_error(nd.ee_linear_velocity, vel), 1e-12) << "ee velocity";
    EXPECT_LT(rel_error(nd.ee_dvel_dq, vq), 1e-12) << "d v_ee / dq";
    EXPECT_LT(rel_error(nd.ee_dvel_dv, vv), 1e-12) << "d v_ee / dv";

    // Finite differences of the node's own values.
    const auto node_at = [&](const VQ& q, const VQ& v, const VQ& tau) {
      typename A::Node o;
      api.node_derivatives(q, v, tau, o);
      return o;
    };
    const auto fq = [&](auto member) { return [&, member](const VQ& q) { return Eigen::VectorXd(member(node_at(q, s.v, s.tau))); }; };
    const auto fv = [&](auto member) { return [&, member](const VQ& v) { return Eigen::VectorXd(member(node_at(s.q, v, s.tau))); }; };
    const auto ddq_of = [](const typename A::Node& o) { return o.ddq; };
    const auto g_of = [](const typename A::Node& o) { return o.g; };
    const auto p_of = [](const typename A::Node& o) { return o.ee_position; };
    const auto vel_of = [](const typename A::Node& o) { return o.ee_linear_velocity; };
    EXPECT_LT(fd_error(nd.dddq_dq, central_difference<N>(fq(ddq_of), s.q)), tol) << "node d ddq / dq";
    EXPECT_LT(fd_error(nd.dddq_dv, central_difference<N>(fv(ddq_of), s.v)), tol) << "node d ddq / dv";
    const auto ftau = [&](const VQ& tau) { return Eigen::VectorXd(node_at(s.q, s.v, tau).ddq); };
    EXPECT_LT(fd_error(nd.Minv, central_difference<N>(ftau, s.tau)), tol) << "node d ddq / dtau";
    EXPECT_LT(fd_error(nd.dg_dq, central_difference<N>(fq(g_of), s.q)), tol) << "node dg/dq";
    EXPECT_LT(fd_error(nd.ee_jacobian.template topRows<3>(), central_difference<N>(fq(p_of), s.q)), tol) << "node J linear";
    EXPECT_LT(fd_error(nd.ee_dvel_dq, central_difference<N>(fq(vel_of), s.q)), tol) << "node d v_ee / dq";
    EXPECT_LT(fd_error(nd.ee_dvel_dv, central_difference<N>(fv(vel_of), s.v)), tol) << "node d v_ee / dv";
  }
}

template <int N, int NF>
void check_identities(const Api<N, NF>& api, unsigned seed) {
  using VQ = typename Api<N, NF>::VQ;
  using MQ = typename Api<N, NF>::MQ;
  for (const auto& s : samples(api, 16, seed)) {
    MQ M, Minv;
    api.crba(s.q, M);
    api.minv(s.q, Minv);
    EXPECT_EQ((M - M.transpose()).cwiseAbs().maxCoeff(), 0.0) << "M symmetric";
    EXPECT_EQ((Minv - Minv.transpose()).cwiseAbs().maxCoeff(), 0.0) << "Minv symmetric";
    const Eigen::SelfAdjointEigenSolver<MQ> eig(M);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0) << "M positive definite";
    EXPECT_LT((M * Minv - MQ::Identity()).cwiseAbs().maxCoeff(), 1e-10) << "M Minv = I";

    VQ tau, a, n, n0, g, nv;
    api.rnea(s.q, s.v, s.a, tau);
    api.aba(s.q, s.v, tau, a);
    EXPECT_LT((a - s.a).cwiseAbs().maxCoeff(), 1e-9) << "aba(rnea(a)) = a";
    api.nle(s.q, s.v, n);
    api.rnea(s.q, s.v, VQ::Zero(), nv);
    EXPECT_LT(rel_error(n, nv), 1e-12) << "nle = rnea(q, v, 0)";
    EXPECT_LT(rel_error(tau, M * s.a + n), 1e-11) << "rnea = M a + nle";
    api.gravity(s.q, g);
    api.nle(s.q, VQ::Zero(), n0);
    EXPECT_LT(rel_error(g, n0), 1e-12) << "gravity = nle(q, 0)";

    VQ ddq;
    MQ dq, dv, Minv2;
    api.aba_derivatives(s.q, s.v, s.tau, ddq, dq, dv, Minv2);
    VQ ddq_aba;
    api.aba(s.q, s.v, s.tau, ddq_aba);
    EXPECT_LT(rel_error(ddq, ddq_aba), 1e-10) << "aba_derivatives ddq = aba";
    EXPECT_LT(rel_error(Minv2, Minv), 1e-12) << "aba_derivatives Minv = minv";
    // d ddq / dq = -Minv d tau / dq at (q, v, ddq).
    MQ tq, tv;
    api.rnea_derivatives(s.q, s.v, ddq, tq, tv);
    EXPECT_LT(rel_error(dq, -Minv * tq), 1e-10);
    EXPECT_LT(rel_error(dv, -Minv * tv), 1e-10);

    // Power balance: d/dt (1/2 v^T M v) = v^T (tau - g) along the motion (the Coriolis term does
    // no work, M' - 2C is skew), checked with a central difference in time.
    const auto kinetic = [&](double t) {
      const VQ q = s.q + t * s.v + 0.5 * t * t * ddq;
      const VQ v = s.v + t * ddq;
      MQ Mt;
      api.crba(q, Mt);
      return 0.5 * v.dot(Mt * v);
    };
    api.gravity(s.q, g);
    const double power = s.v.dot(s.tau - g);
    const double dkdt = derivative(kinetic, 1e-4);
    EXPECT_NEAR(dkdt, power, 1e-8 * std::max(1.0, std::fabs(power))) << "energy rate";
  }
}

}  // namespace dyncheck
