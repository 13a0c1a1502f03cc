// Analytic derivatives of every cost term and of the full node linearisation (Fx, Fu, Lx, Lu, Lxx, Lxu,
// Luu) against central finite differences, on the iiwa 14 (7 joints) and the UR5 (6, the solver's
// 6-joint instantiation). Gauss-Newton Hessians are checked against
// w R^T A R with the residual Jacobian R taken by finite differences of residuals the test builds itself
// from the robot's value functions.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <functional>
#include <random>

#include "robot_cases.hpp"
#include "solver/node.hpp"

namespace solver::generic {

namespace {

using Fun = std::function<Eigen::VectorXd(const Eigen::VectorXd&)>;

Eigen::MatrixXd fd_jacobian(const Fun& f, const Eigen::VectorXd& z, double h = 1e-6) {
  const Eigen::VectorXd f0 = f(z);
  Eigen::MatrixXd J(f0.size(), z.size());
  for (int i = 0; i < z.size(); ++i) {
    Eigen::VectorXd zp = z, zm = z;
    zp(i) += h;
    zm(i) -= h;
    J.col(i) = (f(zp) - f(zm)) / (2 * h);
  }
  return J;
}

double rel_err(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).lpNorm<Eigen::Infinity>() / std::max(1.0, b.lpNorm<Eigen::Infinity>());
}

template <int Nq>
Eigen::VectorXd z_of(const VectorX<Nq>& x, const VectorU<Nq>& u) {
  Eigen::VectorXd z(kNx<Nq> + kNu<Nq>);
  z << x, u;
  return z;
}
template <int Nq>
VectorX<Nq> x_of(const Eigen::VectorXd& z) { return z.head(kNx<Nq>); }
template <int Nq>
VectorU<Nq> u_of(const Eigen::VectorXd& z) { return z.tail(kNu<Nq>); }

template <int Nq>
struct Sample {
  VectorX<Nq> x;
  VectorU<Nq> u;
};

// The state entries the limit samples put beyond the limits: q_1 above its upper bound, v_2 below -v_max.
constexpr int kAboveUpper = 1;
template <int Nq>
constexpr int kBelowLower = Nq + 2;

// Around the reach start q0; with beyond_limits q_1 0.2 rad above q_upper and v_2 0.15 rad/s below -v_max.
template <int Nq>
std::vector<Sample<Nq>> samples(const RobotModel<Nq>& robot, const ReachTask<Nq>& task, bool beyond_limits) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  std::vector<Sample<Nq>> out;
  for (int n = 0; n < 6; ++n) {
    Sample<Nq> s;
    s.x.setZero();
    s.x.template head<Nq>() = task.q0;
    for (int i = 0; i < kNq<Nq>; ++i) {
      s.x(i) += 0.6 * d(rng);
      s.x(kNq<Nq> + i) = 1.2 * d(rng);
    }
    if (beyond_limits) {
      s.x(kAboveUpper) = task.limits.q_upper[kAboveUpper] + 0.2;
      s.x(kBelowLower<Nq>) = -task.limits.v_max[2] - 0.15;
    }
    VectorQ<Nq> g;
    robot.gravity(s.x.template head<kNq<Nq>>(), g);
    for (int i = 0; i < kNu<Nq>; ++i) s.u(i) = g(i) + 5.0 * d(rng);
    out.push_back(s);
  }
  return out;
}

// The reach costs with every term on (gravity_q control reference, velocity term, a target).
template <int Nq>
NodeCosts<Nq> all_terms(const ReachTask<Nq>& task, bool pinocchio_dq) {
  ReachOptions o;
  o.gravity_q_and_velocity = true;
  auto p = make_reach_problem(task, o);
  NodeCosts<Nq> c = p->node(0);
  c.ee_velocity_weight = 0.7;
  c.ee_velocity_pinocchio_dq = pinocchio_dq;
  c.state_ref(3) = 0.2;
  c.state_ref(Nq + 3) = -0.3;
  return c;
}

Matrix3 skew(const Vector3& w) {
  Matrix3 W;
  W << 0.0, -w.z(), w.y(), w.z(), 0.0, -w.x(), -w.y(), w.x(), 0.0;
  return W;
}

// Residual and activation weights of one term, built independently of the solver's code.
struct Residual {
  Fun r;                  // r(z), z = (x, u)
  Eigen::VectorXd a;      // activation weights (diag A), per residual entry, at z
};

template <int Nq>
Residual residual_of(const RobotModel<Nq>& robot, CostTerm term, const NodeCosts<Nq>& c, const Eigen::VectorXd& z0) {
  Residual res;
  switch (term) {
    case CostTerm::EePosition:
      res.r = [&robot, c](const Eigen::VectorXd& z) {
        Vector3 p;
        robot.ee_position(x_of<Nq>(z).template head<kNq<Nq>>(), p);
        return Eigen::VectorXd(p - c.ee_position_target);
      };
      res.a = Eigen::VectorXd::Ones(3);
      break;
    case CostTerm::EeVelocity:
      res.r = [&robot](const Eigen::VectorXd& z) {
        Vector3 p, v;
        robot.ee_linear_velocity(x_of<Nq>(z).template head<kNq<Nq>>(), x_of<Nq>(z).template tail<kNv<Nq>>(), p, v);
        return Eigen::VectorXd(v);
      };
      res.a = Eigen::VectorXd::Ones(3);
      break;
    case CostTerm::StateReg:
      res.r = [c](const Eigen::VectorXd& z) { return Eigen::VectorXd(x_of<Nq>(z) - c.state_ref); };
      res.a = c.state_activation;
      break;
    case CostTerm::ControlReg:
      res.r = [&robot](const Eigen::VectorXd& z) {
        VectorQ<Nq> g;
        robot.gravity(x_of<Nq>(z).template head<kNq<Nq>>(), g);
        return Eigen::VectorXd(u_of<Nq>(z) - g);
      };
      res.a = Eigen::VectorXd::Ones(kNu<Nq>);
      break;
    case CostTerm::StateLimits: {
      res.r = [](const Eigen::VectorXd& z) { return Eigen::VectorXd(x_of<Nq>(z)); };
      const VectorX<Nq> x = x_of<Nq>(z0);
      res.a = ((x.array() <= c.limits_lower.array()) || (x.array() >= c.limits_upper.array())).template cast<double>();
      break;
    }
  }
  return res;
}

template <int Nq>
double weight_of(CostTerm term, const NodeCosts<Nq>& c) {
  switch (term) {
    case CostTerm::EePosition: return c.ee_position_weight;
    case CostTerm::EeVelocity: return c.ee_velocity_weight;
    case CostTerm::StateReg: return c.state_weight;
    case CostTerm::ControlReg: return c.control_weight;
    case CostTerm::StateLimits: return c.limits_weight;
  }
  return 0.0;
}

const CostTerm kTerms[] = {CostTerm::EePosition, CostTerm::EeVelocity, CostTerm::StateReg, CostTerm::ControlReg,
                           CostTerm::StateLimits};

}  // namespace

template <class Robot>
class CostTerms : public ::testing::Test {};
template <class Robot>
class Node : public ::testing::Test {};
using Robots = ::testing::Types<solver_test::Iiwa14, solver_test::Ur5>;
TYPED_TEST_SUITE(CostTerms, Robots);
TYPED_TEST_SUITE(Node, Robots);

// Within and beyond the state limits.
TYPED_TEST(CostTerms, GradientAndGaussNewtonHessianMatchFiniteDifferences) {
  constexpr int Nq = TypeParam::kNq;
  const RobotModel<Nq>& robot = TypeParam::robot();
  const ReachTask<Nq> task = TypeParam::reach();
  const NodeCosts<Nq> c = all_terms(task, false);
  for (bool beyond_limits : {false, true})
  for (const Sample<Nq>& s : samples(robot, task, beyond_limits)) {
    const Eigen::VectorXd z0 = z_of<Nq>(s.x, s.u);
    for (CostTerm term : kTerms) {
      SCOPED_TRACE(static_cast<int>(term));
      CostDerivatives<Nq> d;
      evaluate_cost_term(robot, c, term, s.x, &s.u, d);
      // value
      EXPECT_NEAR(d.value, cost_term_value(robot, c, term, s.x, &s.u), 1e-12 * std::max(1.0, std::abs(d.value)));
      // gradient
      const Fun l = [&](const Eigen::VectorXd& z) {
        const VectorU<Nq> u = u_of<Nq>(z);
        return Eigen::VectorXd::Constant(1, cost_term_value(robot, c, term, x_of<Nq>(z), &u));
      };
      const Eigen::MatrixXd g = fd_jacobian(l, z0).transpose();
      EXPECT_LT(rel_err(d.Lx, g.topRows(kNx<Nq>)), 1e-6);
      EXPECT_LT(rel_err(d.Lu, g.bottomRows(kNu<Nq>)), 1e-6);
      // Gauss-Newton Hessian from the finite-difference residual Jacobian
      const Residual res = residual_of(robot, term, c, z0);
      const Eigen::MatrixXd R = fd_jacobian(res.r, z0);
      const Eigen::MatrixXd H = weight_of(term, c) * R.transpose() * res.a.asDiagonal() * R;
      EXPECT_LT(rel_err(d.Lxx, H.topLeftCorner(kNx<Nq>, kNx<Nq>)), 1e-6);
      EXPECT_LT(rel_err(d.Lxu, H.topRightCorner(kNx<Nq>, kNu<Nq>)), 1e-6);
      EXPECT_LT(rel_err(d.Luu, H.bottomRightCorner(kNu<Nq>, kNu<Nq>)), 1e-6);
    }
  }
}

TYPED_TEST(CostTerms, BarrierIsActiveInTheLimitSamples) {
  constexpr int Nq = TypeParam::kNq;
  const RobotModel<Nq>& robot = TypeParam::robot();
  const ReachTask<Nq> task = TypeParam::reach();
  const NodeCosts<Nq> c = all_terms(task, false);
  const Sample<Nq> s = samples(robot, task, true)[0];
  CostDerivatives<Nq> d;
  evaluate_cost_term(robot, c, CostTerm::StateLimits, s.x, &s.u, d);
  EXPECT_GT(d.value, 0.0);
  EXPECT_GT(d.Lx(kAboveUpper), 0.0);
  EXPECT_LT(d.Lx(kBelowLower<Nq>), 0.0);
  EXPECT_EQ(d.Lxx(kAboveUpper, kAboveUpper), c.limits_weight);
  EXPECT_EQ(d.Lxx(0, 0), 0.0);
}

TYPED_TEST(CostTerms, PinocchioVelocityConventionIsTheExactDerivativeMinusOmegaCrossJ) {
  constexpr int Nq = TypeParam::kNq;
  const RobotModel<Nq>& robot = TypeParam::robot();
  const ReachTask<Nq> task = TypeParam::reach();
  const NodeCosts<Nq> exact = all_terms(task, false);
  const NodeCosts<Nq> pin = all_terms(task, true);
  for (const Sample<Nq>& s : samples(robot, task, false)) {
    CostDerivatives<Nq> de, dp;
    evaluate_cost_term(robot, exact, CostTerm::EeVelocity, s.x, &s.u, de);
    evaluate_cost_term(robot, pin, CostTerm::EeVelocity, s.x, &s.u, dp);
    Vector3 p;
    Matrix6Q<Nq> J;
    robot.ee_jacobian(s.x.template head<kNq<Nq>>(), p, J);
    const Vector3 w = J.template bottomRows<3>() * s.x.template tail<kNv<Nq>>();
    const Vector3 vel = J.template topRows<3>() * s.x.template tail<kNv<Nq>>();
    const Matrix3Q<Nq> Dq_exact = fd_jacobian(
        [&](const Eigen::VectorXd& q) {
          Vector3 pp, vv;
          robot.ee_linear_velocity(q, s.x.template tail<kNv<Nq>>(), pp, vv);
          return Eigen::VectorXd(vv);
        },
        Eigen::VectorXd(s.x.template head<kNq<Nq>>()));
    const Matrix3Q<Nq> Dq_pin = Dq_exact - skew(w) * J.template topRows<3>();
    const VectorQ<Nq> expected = pin.ee_velocity_weight * Dq_pin.transpose() * vel;
    EXPECT_LT(rel_err(dp.Lx.template head<kNq<Nq>>(), expected), 1e-6);
    EXPECT_LT(rel_err(dp.Lx.template tail<kNv<Nq>>(), de.Lx.template tail<kNv<Nq>>()), 1e-12);
    EXPECT_GT((dp.Lx - de.Lx).norm(), 1e-6 * de.Lx.norm());  // the conventions really differ
  }
}

TYPED_TEST(Node, RunningLinearisationMatchesFiniteDifferences) {
  constexpr int Nq = TypeParam::kNq;
  const RobotModel<Nq>& robot = TypeParam::robot();
  const ReachTask<Nq> task = TypeParam::reach();
  const double dt = 0.03;
  for (bool pinocchio_dq : {false, true}) {
    const NodeCosts<Nq> c = all_terms(task, pinocchio_dq);
    for (const Sample<Nq>& s : samples(robot, task, true)) {
      RunningLinearisation<Nq> lin;
      VectorX<Nq> xnext;
      const double l = running_linearise(robot, c, dt, s.x, s.u, xnext, lin);
      DenseLinearisation<Nq> d;
      to_dense(lin, dt, d);
      VectorX<Nq> xnext_calc;
      EXPECT_NEAR(l, running_calc(robot, c, dt, s.x, s.u, xnext_calc), 1e-12 * std::max(1.0, l));
      EXPECT_LT((xnext - xnext_calc).norm(), 1e-12);
      const Eigen::VectorXd z0 = z_of<Nq>(s.x, s.u);
      // dynamics
      const Eigen::MatrixXd F = fd_jacobian(
          [&](const Eigen::VectorXd& z) {
            VectorX<Nq> xn;
            running_calc(robot, c, dt, x_of<Nq>(z), u_of<Nq>(z), xn);
            return Eigen::VectorXd(xn);
          },
          z0);
      EXPECT_LT(rel_err(d.Fx, F.leftCols(kNx<Nq>)), 1e-6);
      EXPECT_LT(rel_err(d.Fu, F.rightCols(kNu<Nq>)), 1e-6);
      // cost gradient (exact mode: against finite differences of the node cost)
      Eigen::VectorXd g_expected = dt * Eigen::VectorXd::Zero(kNx<Nq> + kNu<Nq>);
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kNx<Nq> + kNu<Nq>, kNx<Nq> + kNu<Nq>);
      for (CostTerm term : kTerms) {
        CostDerivatives<Nq> dd;
        evaluate_cost_term(robot, c, term, s.x, &s.u, dd);
        g_expected.head(kNx<Nq>) += dt * dd.Lx;
        g_expected.tail(kNu<Nq>) += dt * dd.Lu;
        const Residual res = residual_of(robot, term, c, z0);
        const Eigen::MatrixXd R = fd_jacobian(res.r, z0);
        if (term == CostTerm::EeVelocity && pinocchio_dq) continue;  // convention checked above
        H += dt * weight_of(term, c) * R.transpose() * res.a.asDiagonal() * R;
      }
      EXPECT_LT(rel_err(d.Lx, g_expected.head(kNx<Nq>)), 1e-12);
      EXPECT_LT(rel_err(d.Lu, g_expected.tail(kNu<Nq>)), 1e-12);
      if (!pinocchio_dq) {
        const Eigen::MatrixXd g = fd_jacobian(
            [&](const Eigen::VectorXd& z) {
              VectorX<Nq> xn;
              return Eigen::VectorXd::Constant(1, running_calc(robot, c, dt, x_of<Nq>(z), u_of<Nq>(z), xn));
            },
            z0).transpose();
        EXPECT_LT(rel_err(d.Lx, g.topRows(kNx<Nq>)), 1e-6);
        EXPECT_LT(rel_err(d.Lu, g.bottomRows(kNu<Nq>)), 1e-6);
        EXPECT_LT(rel_err(d.Lxx, H.topLeftCorner(kNx<Nq>, kNx<Nq>)), 1e-6);
        EXPECT_LT(rel_err(d.Lxu, H.topRightCorner(kNx<Nq>, kNu<Nq>)), 1e-6);
        EXPECT_LT(rel_err(d.Luu, H.bottomRightCorner(kNu<Nq>, kNu<Nq>)), 1e-6);
      }
    }
  }
}

TYPED_TEST(Node, TerminalLinearisationMatchesFiniteDifferences) {
  constexpr int Nq = TypeParam::kNq;
  const RobotModel<Nq>& robot = TypeParam::robot();
  const ReachTask<Nq> task = TypeParam::reach();
  NodeCosts<Nq> c = all_terms(task, false);
  c.control_weight = 5.0;  // ignored on the terminal node
  for (const Sample<Nq>& s : samples(robot, task, true)) {
    TerminalLinearisation lin;
    const double l = terminal_linearise(robot, c, s.x, lin);
    EXPECT_NEAR(l, terminal_calc(robot, c, s.x), 1e-12 * std::max(1.0, l));
    DenseLinearisation<Nq> d;
    to_dense(lin, d);
    const Eigen::VectorXd x0 = s.x;
    const Eigen::MatrixXd g = fd_jacobian(
        [&](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, terminal_calc(robot, c, x)); }, x0)
                                  .transpose();
    EXPECT_LT(rel_err(d.Lx, g), 1e-6);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kNx<Nq>, kNx<Nq>);
    const Eigen::VectorXd z0 = z_of<Nq>(s.x, VectorU<Nq>::Zero());
    for (CostTerm term : kTerms) {
      if (term == CostTerm::ControlReg) continue;
      const Residual res = residual_of(robot, term, c, z0);
      const Eigen::MatrixXd R = fd_jacobian(res.r, z0).leftCols(kNx<Nq>);
      H += weight_of(term, c) * R.transpose() * res.a.asDiagonal() * R;
    }
    EXPECT_LT(rel_err(d.Lxx, H), 1e-6);
  }
}

}  // namespace solver::generic
