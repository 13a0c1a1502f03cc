// Analytic derivatives of every cost term and of the full node linearisation (Fx, Fu, Lx, Lu, Lxx, Lxu,
// Luu) against central finite differences on the iiwa 14. Gauss-Newton Hessians are checked against
// w R^T A R with the residual Jacobian R taken by finite differences of residuals the test builds itself
// from the robot's value functions.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <functional>
#include <random>

#include "solver/iiwa_robot.hpp"
#include "solver/node.hpp"
#include "solver/reach.hpp"

using namespace solver;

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

Eigen::VectorXd z_of(const VectorX& x, const VectorU& u) {
  Eigen::VectorXd z(kNx + kNu);
  z << x, u;
  return z;
}
VectorX x_of(const Eigen::VectorXd& z) { return z.head(kNx); }
VectorU u_of(const Eigen::VectorXd& z) { return z.tail(kNu); }

struct Sample {
  VectorX x;
  VectorU u;
};

std::vector<Sample> samples(bool beyond_limits) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  const RobotModel& robot = iiwa14_robot();
  std::vector<Sample> out;
  for (int n = 0; n < 6; ++n) {
    Sample s;
    s.x << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0, 0, 0, 0, 0, 0, 0, 0;
    for (int i = 0; i < kNq; ++i) {
      s.x(i) += 0.6 * d(rng);
      s.x(kNq + i) = 1.2 * d(rng);
    }
    if (beyond_limits) {
      s.x(1) = 2.3;   // > q_upper 2.0944
      s.x(9) = -1.9;  // < -v_max 1.74533
    }
    VectorQ g;
    robot.gravity(s.x.head<kNq>(), g);
    for (int i = 0; i < kNu; ++i) s.u(i) = g(i) + 5.0 * d(rng);
    out.push_back(s);
  }
  return out;
}

// The reach costs with every term on (gravity_q control reference, velocity term, a target).
NodeCosts all_terms(bool pinocchio_dq) {
  ReachOptions o;
  o.gravity_q_and_velocity = true;
  auto p = make_reach_problem(o);
  NodeCosts c = p->node(0);
  c.ee_velocity_weight = 0.7;
  c.ee_velocity_pinocchio_dq = pinocchio_dq;
  c.state_ref(3) = 0.2;
  c.state_ref(10) = -0.3;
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

Residual residual_of(CostTerm term, const NodeCosts& c, const Eigen::VectorXd& z0) {
  const RobotModel& robot = iiwa14_robot();
  Residual res;
  switch (term) {
    case CostTerm::EePosition:
      res.r = [&robot, c](const Eigen::VectorXd& z) {
        Vector3 p;
        robot.ee_position(x_of(z).head<kNq>(), p);
        return Eigen::VectorXd(p - c.ee_position_target);
      };
      res.a = Eigen::VectorXd::Ones(3);
      break;
    case CostTerm::EeVelocity:
      res.r = [&robot](const Eigen::VectorXd& z) {
        Vector3 p, v;
        robot.ee_linear_velocity(x_of(z).head<kNq>(), x_of(z).tail<kNv>(), p, v);
        return Eigen::VectorXd(v);
      };
      res.a = Eigen::VectorXd::Ones(3);
      break;
    case CostTerm::StateReg:
      res.r = [c](const Eigen::VectorXd& z) { return Eigen::VectorXd(x_of(z) - c.state_ref); };
      res.a = c.state_activation;
      break;
    case CostTerm::ControlReg:
      res.r = [&robot](const Eigen::VectorXd& z) {
        VectorQ g;
        robot.gravity(x_of(z).head<kNq>(), g);
        return Eigen::VectorXd(u_of(z) - g);
      };
      res.a = Eigen::VectorXd::Ones(kNu);
      break;
    case CostTerm::StateLimits: {
      res.r = [](const Eigen::VectorXd& z) { return Eigen::VectorXd(x_of(z)); };
      const VectorX x = x_of(z0);
      res.a = ((x.array() <= c.limits_lower.array()) || (x.array() >= c.limits_upper.array())).cast<double>();
      break;
    }
  }
  return res;
}

double weight_of(CostTerm term, const NodeCosts& c) {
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

class CostTerms : public ::testing::TestWithParam<bool> {};  // param: beyond the state limits

TEST_P(CostTerms, GradientAndGaussNewtonHessianMatchFiniteDifferences) {
  const RobotModel& robot = iiwa14_robot();
  const NodeCosts c = all_terms(false);
  for (const Sample& s : samples(GetParam())) {
    const Eigen::VectorXd z0 = z_of(s.x, s.u);
    for (CostTerm term : kTerms) {
      SCOPED_TRACE(static_cast<int>(term));
      CostDerivatives d;
      evaluate_cost_term(robot, c, term, s.x, &s.u, d);
      // value
      EXPECT_NEAR(d.value, cost_term_value(robot, c, term, s.x, &s.u), 1e-12 * std::max(1.0, std::abs(d.value)));
      // gradient
      const Fun l = [&](const Eigen::VectorXd& z) {
        const VectorU u = u_of(z);
        return Eigen::VectorXd::Constant(1, cost_term_value(robot, c, term, x_of(z), &u));
      };
      const Eigen::MatrixXd g = fd_jacobian(l, z0).transpose();
      EXPECT_LT(rel_err(d.Lx, g.topRows(kNx)), 1e-6);
      EXPECT_LT(rel_err(d.Lu, g.bottomRows(kNu)), 1e-6);
      // Gauss-Newton Hessian from the finite-difference residual Jacobian
      const Residual res = residual_of(term, c, z0);
      const Eigen::MatrixXd R = fd_jacobian(res.r, z0);
      const Eigen::MatrixXd H = weight_of(term, c) * R.transpose() * res.a.asDiagonal() * R;
      EXPECT_LT(rel_err(d.Lxx, H.topLeftCorner(kNx, kNx)), 1e-6);
      EXPECT_LT(rel_err(d.Lxu, H.topRightCorner(kNx, kNu)), 1e-6);
      EXPECT_LT(rel_err(d.Luu, H.bottomRightCorner(kNu, kNu)), 1e-6);
    }
  }
}
INSTANTIATE_TEST_SUITE_P(Limits, CostTerms, ::testing::Values(false, true));

TEST(CostTerms, BarrierIsActiveInTheLimitSamples) {
  const RobotModel& robot = iiwa14_robot();
  const NodeCosts c = all_terms(false);
  const Sample s = samples(true)[0];
  CostDerivatives d;
  evaluate_cost_term(robot, c, CostTerm::StateLimits, s.x, &s.u, d);
  EXPECT_GT(d.value, 0.0);
  EXPECT_GT(d.Lx(1), 0.0);
  EXPECT_LT(d.Lx(9), 0.0);
  EXPECT_EQ(d.Lxx(1, 1), c.limits_weight);
  EXPECT_EQ(d.Lxx(0, 0), 0.0);
}

TEST(CostTerms, PinocchioVelocityConventionIsTheExactDerivativeMinusOmegaCrossJ) {
  const RobotModel& robot = iiwa14_robot();
  const NodeCosts exact = all_terms(false);
  const NodeCosts pin = all_terms(true);
  for (const Sample& s : samples(false)) {
    CostDerivatives de, dp;
    evaluate_cost_term(robot, exact, CostTerm::EeVelocity, s.x, &s.u, de);
    evaluate_cost_term(robot, pin, CostTerm::EeVelocity, s.x, &s.u, dp);
    Vector3 p;
    Matrix6Q J;
    robot.ee_jacobian(s.x.head<kNq>(), p, J);
    const Vector3 w = J.bottomRows<3>() * s.x.tail<kNv>();
    const Vector3 vel = J.topRows<3>() * s.x.tail<kNv>();
    const Matrix3Q Dq_exact = fd_jacobian(
        [&](const Eigen::VectorXd& q) {
          Vector3 pp, vv;
          robot.ee_linear_velocity(q, s.x.tail<kNv>(), pp, vv);
          return Eigen::VectorXd(vv);
        },
        Eigen::VectorXd(s.x.head<kNq>()));
    const Matrix3Q Dq_pin = Dq_exact - skew(w) * J.topRows<3>();
    const VectorQ expected = pin.ee_velocity_weight * Dq_pin.transpose() * vel;
    EXPECT_LT(rel_err(dp.Lx.head<kNq>(), expected), 1e-6);
    EXPECT_LT(rel_err(dp.Lx.tail<kNv>(), de.Lx.tail<kNv>()), 1e-12);
    EXPECT_GT((dp.Lx - de.Lx).norm(), 1e-6 * de.Lx.norm());  // the conventions really differ
  }
}

TEST(Node, RunningLinearisationMatchesFiniteDifferences) {
  const RobotModel& robot = iiwa14_robot();
  const double dt = 0.03;
  for (bool pinocchio_dq : {false, true}) {
    const NodeCosts c = all_terms(pinocchio_dq);
    for (const Sample& s : samples(true)) {
      RunningLinearisation lin;
      VectorX xnext;
      const double l = running_linearise(robot, c, dt, s.x, s.u, xnext, lin);
      DenseLinearisation d;
      to_dense(lin, dt, d);
      VectorX xnext_calc;
      EXPECT_NEAR(l, running_calc(robot, c, dt, s.x, s.u, xnext_calc), 1e-12 * std::max(1.0, l));
      EXPECT_LT((xnext - xnext_calc).norm(), 1e-12);
      const Eigen::VectorXd z0 = z_of(s.x, s.u);
      // dynamics
      const Eigen::MatrixXd F = fd_jacobian(
          [&](const Eigen::VectorXd& z) {
            VectorX xn;
            running_calc(robot, c, dt, x_of(z), u_of(z), xn);
            return Eigen::VectorXd(xn);
          },
          z0);
      EXPECT_LT(rel_err(d.Fx, F.leftCols(kNx)), 1e-6);
      EXPECT_LT(rel_err(d.Fu, F.rightCols(kNu)), 1e-6);
      // cost gradient (exact mode: against finite differences of the node cost)
      Eigen::VectorXd g_expected = dt * Eigen::VectorXd::Zero(kNx + kNu);
      Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kNx + kNu, kNx + kNu);
      for (CostTerm term : kTerms) {
        CostDerivatives dd;
        evaluate_cost_term(robot, c, term, s.x, &s.u, dd);
        g_expected.head(kNx) += dt * dd.Lx;
        g_expected.tail(kNu) += dt * dd.Lu;
        const Residual res = residual_of(term, c, z0);
        const Eigen::MatrixXd R = fd_jacobian(res.r, z0);
        if (term == CostTerm::EeVelocity && pinocchio_dq) continue;  // convention checked above
        H += dt * weight_of(term, c) * R.transpose() * res.a.asDiagonal() * R;
      }
      EXPECT_LT(rel_err(d.Lx, g_expected.head(kNx)), 1e-12);
      EXPECT_LT(rel_err(d.Lu, g_expected.tail(kNu)), 1e-12);
      if (!pinocchio_dq) {
        const Eigen::MatrixXd g = fd_jacobian(
            [&](const Eigen::VectorXd& z) {
              VectorX xn;
              return Eigen::VectorXd::Constant(1, running_calc(robot, c, dt, x_of(z), u_of(z), xn));
            },
            z0).transpose();
        EXPECT_LT(rel_err(d.Lx, g.topRows(kNx)), 1e-6);
        EXPECT_LT(rel_err(d.Lu, g.bottomRows(kNu)), 1e-6);
        EXPECT_LT(rel_err(d.Lxx, H.topLeftCorner(kNx, kNx)), 1e-6);
        EXPECT_LT(rel_err(d.Lxu, H.topRightCorner(kNx, kNu)), 1e-6);
        EXPECT_LT(rel_err(d.Luu, H.bottomRightCorner(kNu, kNu)), 1e-6);
      }
    }
  }
}

TEST(Node, TerminalLinearisationMatchesFiniteDifferences) {
  const RobotModel& robot = iiwa14_robot();
  NodeCosts c = all_terms(false);
  c.control_weight = 5.0;  // ignored on the terminal node
  for (const Sample& s : samples(true)) {
    TerminalLinearisation lin;
    const double l = terminal_linearise(robot, c, s.x, lin);
    EXPECT_NEAR(l, terminal_calc(robot, c, s.x), 1e-12 * std::max(1.0, l));
    DenseLinearisation d;
    to_dense(lin, d);
    const Eigen::VectorXd x0 = s.x;
    const Eigen::MatrixXd g = fd_jacobian(
        [&](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, terminal_calc(robot, c, x)); }, x0)
                                  .transpose();
    EXPECT_LT(rel_err(d.Lx, g), 1e-6);
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(kNx, kNx);
    const Eigen::VectorXd z0 = z_of(s.x, VectorU::Zero());
    for (CostTerm term : kTerms) {
      if (term == CostTerm::ControlReg) continue;
      const Residual res = residual_of(term, c, z0);
      const Eigen::MatrixXd R = fd_jacobian(res.r, z0).leftCols(kNx);
      H += weight_of(term, c) * R.transpose() * res.a.asDiagonal() * R;
    }
    EXPECT_LT(rel_err(d.Lxx, H), 1e-6);
  }
}
