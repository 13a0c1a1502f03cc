// An LQ problem on the LinearRobot mock, and a dense reference solution of it that is built only from
// node values (finite differences of an exactly quadratic / affine problem are exact with step 1).
#pragma once

#include <Eigen/Dense>
#include <memory>
#include <random>
#include <span>
#include <type_traits>
#include <vector>

#include "solver/fddp.hpp"
#include "solver/linear_robot.hpp"
#include "solver/node.hpp"

namespace lqtest {

namespace sg = solver::generic;
using solver::ControlReference;
using solver::Vector3;

template <int Nq = 7>
inline sg::LinearRobot<Nq> make_robot(unsigned seed = 3) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  sg::LinearRobot<Nq> r;
  sg::MatrixQ<Nq> S;
  for (int i = 0; i < sg::kNq<Nq>; ++i)
    for (int j = 0; j < sg::kNq<Nq>; ++j) S(i, j) = d(rng);
  r.B = 0.3 * S * S.transpose() + 0.5 * sg::MatrixQ<Nq>::Identity();  // SPD, like M^-1
  for (int i = 0; i < sg::kNq<Nq>; ++i)
    for (int j = 0; j < sg::kNq<Nq>; ++j) {
      r.Aq(i, j) = 0.3 * d(rng);
      r.Av(i, j) = 0.1 * d(rng);
      r.G(i, j) = 2.0 * d(rng);
    }
  r.Aq.diagonal().array() -= 2.0;
  r.Av.diagonal().array() -= 0.5;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < sg::kNq<Nq>; ++j) r.C(i, j) = 0.3 * d(rng);
  r.p0 = Vector3(0.1, -0.2, 0.9);
  for (int i = 0; i < sg::kNq<Nq>; ++i) {
    r.g0(i) = 5.0 * d(rng);
    r.a0(i) = 0.2 * d(rng);
  }
  return r;
}

// Quadratic costs on every node (no active barrier): the problem is exactly LQ.
template <int Nq = 7>
inline std::unique_ptr<sg::OcpProblem<Nq>> make_problem(int N, bool gravity_q = true) {
  auto p = std::make_unique<sg::OcpProblem<Nq>>();
  p->N = N;
  p->dt = 0.05;
  const double q0[] = {0.1, -0.3, 0.2, 0.5, -0.1, 0.4, 0.0}, v0[] = {0.2, 0.0, -0.1, 0.0, 0.3, 0.0, 0.1};
  for (int i = 0; i < Nq; ++i) {
    p->x0(i) = q0[i % 7];
    p->x0(Nq + i) = v0[i % 7];
  }
  sg::NodeCosts<Nq> run;
  run.ee_position_weight = 1.0;
  run.ee_position_target = Vector3(0.3, 0.1, 0.5);
  run.ee_velocity_weight = 0.1;
  run.state_weight = 1.0;
  run.state_ref.setZero();
  run.state_activation.template head<sg::kNq<Nq>>().setConstant(0.05);
  run.state_activation.template tail<sg::kNv<Nq>>().setConstant(0.2);
  run.control_weight = 0.01;
  run.control_ref = gravity_q ? ControlReference::GravityQ : ControlReference::Constant;
  run.control_ref_value = sg::VectorU<Nq>::Constant(0.5);
  run.limits_weight = 10.0;  // bounds far away: inactive
  run.limits_lower = sg::VectorX<Nq>::Constant(-100.0);
  run.limits_upper = sg::VectorX<Nq>::Constant(100.0);
  sg::NodeCosts<Nq> term = run;
  term.ee_position_weight = 100.0;
  term.ee_velocity_weight = 1.0;
  term.control_weight = 0.0;
  p->set_costs(run, term);
  return p;
}

template <int Nq>
struct DenseSolution {
  std::vector<sg::VectorX<Nq>> xs;
  std::vector<sg::VectorU<Nq>> us;
};

// The cost of node k of `pr` at z = (x_k, u_k) (the terminal node: z = x_N) and, for a running node,
// the next state.
template <int Nq>
struct NodeValue {
  const sg::RobotModel<Nq>& robot;
  const sg::OcpProblem<Nq>& pr;
  int k;
  bool terminal() const { return k == pr.N; }
  int size() const { return terminal() ? sg::kNx<Nq> : sg::kNx<Nq> + sg::kNu<Nq>; }
  double operator()(const Eigen::VectorXd& z, sg::VectorX<Nq>* xnext) const {
    const sg::NodeCosts<Nq>& c = pr.node(k);
    const sg::VectorX<Nq> x = z.head(sg::kNx<Nq>);
    if (terminal()) return sg::terminal_calc(robot, c, x);
    const sg::VectorU<Nq> u = z.tail(sg::kNu<Nq>);
    sg::VectorX<Nq> xn;
    const double l = sg::running_calc(robot, c, pr.dt, x, u, xn);
    if (xnext) *xnext = xn;
    return l;
  }
};

// Adds the node's cost to the QP's Hessian H and gradient g at offset `off`: differences of the
// values around z = 0 with step 1 (exact for a quadratic).
template <int Nq>
inline void add_node_cost(const NodeValue<Nq>& value, int off, Eigen::MatrixXd& H, Eigen::VectorXd& g) {
  const int n = value.size();
  const Eigen::VectorXd z0 = Eigen::VectorXd::Zero(n);
  const double f0 = value(z0, nullptr);
  Eigen::VectorXd fp(n), fm(n);
  for (int i = 0; i < n; ++i) {
    Eigen::VectorXd e = z0;
    e(i) = 1.0;
    fp(i) = value(e, nullptr);
    fm(i) = value(-e, nullptr);
  }
  Eigen::MatrixXd Hk(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      Eigen::VectorXd e = z0;
      e(i) += 1.0;
      e(j) += 1.0;
      Hk(i, j) = value(e, nullptr) - fp(i) - fp(j) + f0;
    }
  H.block(off, off, n, n) += 0.5 * (Hk + Hk.transpose());
  g.segment(off, n) += 0.5 * (fp - fm);
}

// Writes the running node's dynamics into the constraint rows from `row` on: x_{k+1} - F z_k = c0,
// with z_k at column `off` (F from differences with step 1, exact for affine dynamics).
template <int Nq>
inline void add_node_dynamics(const NodeValue<Nq>& value, int off, int row, Eigen::MatrixXd& A, Eigen::VectorXd& b) {
  constexpr int nr = sg::kNx<Nq> + sg::kNu<Nq>;
  const Eigen::VectorXd z0 = Eigen::VectorXd::Zero(nr);
  sg::VectorX<Nq> c0;
  value(z0, &c0);
  A.block(row, off + nr, sg::kNx<Nq>, sg::kNx<Nq>).setIdentity();
  for (int i = 0; i < nr; ++i) {
    Eigen::VectorXd e = z0;
    e(i) = 1.0;
    sg::VectorX<Nq> xi;
    value(e, &xi);
    A.block(row, off + i, sg::kNx<Nq>, 1) = -(xi - c0);
  }
  b.segment(row, sg::kNx<Nq>) = c0;
}

// The solution z of min 1/2 z'Hz + g'z subject to Az = b, from the dense KKT system.
inline Eigen::VectorXd solve_kkt(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& A,
                                 const Eigen::VectorXd& b) {
  const auto nz = H.rows(), nc = A.rows();
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(nz + nc, nz + nc);
  K.topLeftCorner(nz, nz) = H;
  K.topRightCorner(nz, nc) = A.transpose();
  K.bottomLeftCorner(nc, nz) = A;
  Eigen::VectorXd rhs(nz + nc);
  rhs << -g, b;
  return K.fullPivLu().solve(rhs);
}

// Equality-constrained QP in z = (x_0, u_0, ..., x_{N-1}, u_{N-1}, x_N), solved with a dense KKT system.
template <int Nq>
inline DenseSolution<Nq> solve_dense(const sg::RobotModel<Nq>& robot, const sg::OcpProblem<Nq>& pr) {
  const int N = pr.N;
  const int nz = N * (sg::kNx<Nq> + sg::kNu<Nq>) + sg::kNx<Nq>;
  const int nc = (N + 1) * sg::kNx<Nq>;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nz, nz);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(nz);
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(nc, nz);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nc);
  A.block(0, 0, sg::kNx<Nq>, sg::kNx<Nq>).setIdentity();
  b.head(sg::kNx<Nq>) = pr.x0;
  constexpr int nr = sg::kNx<Nq> + sg::kNu<Nq>;
  for (int k = 0; k <= N; ++k) {
    const NodeValue<Nq> value{robot, pr, k};
    add_node_cost(value, k * nr, H, g);
    if (k < N) add_node_dynamics(value, k * nr, (k + 1) * sg::kNx<Nq>, A, b);
  }
  const Eigen::VectorXd sol = solve_kkt(H, g, A, b);
  DenseSolution<Nq> out;
  for (int k = 0; k <= N; ++k) {
    out.xs.push_back(sol.segment(k * nr, sg::kNx<Nq>));
    if (k < N) out.us.push_back(sol.segment(k * nr + sg::kNx<Nq>, sg::kNu<Nq>));
  }
  return out;
}

// Total cost of a trajectory (values path).
template <int Nq>
inline double trajectory_cost(const sg::RobotModel<Nq>& robot, const sg::OcpProblem<Nq>& pr,
                              std::type_identity_t<std::span<const sg::VectorX<Nq>>> xs,
                              std::type_identity_t<std::span<const sg::VectorU<Nq>>> us) {
  double J = 0.0;
  for (int k = 0; k < pr.N; ++k) {
    sg::VectorX<Nq> xn;
    J += sg::running_calc(robot, pr.node(k), pr.dt, xs[static_cast<std::size_t>(k)], us[static_cast<std::size_t>(k)], xn);
  }
  return J + sg::terminal_calc(robot, pr.node(pr.N), xs[static_cast<std::size_t>(pr.N)]);
}

}  // namespace lqtest
