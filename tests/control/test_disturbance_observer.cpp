// The joint-torque disturbance observer (control/disturbance_observer.hpp): on an arm that is the model
// plus a known constant joint torque it converges to that torque with the first-order response of its
// bandwidth, also through the command delay it is told; on the simulated robot whose gravity model is
// 3 % short it finds the missing 3 % of g(q); under sensor noise it stays finite and within its bounds
// (saturating, counted, when the noise is absurd); a non-finite residual resets it to zero; ticks with
// an unknown torque and gaps restart its differencing; bad parameters are named.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <solver/iiwa_robot.hpp>
#include <solver/linear_robot.hpp>
#include <stdexcept>

#include "../support/alloc_counter.hpp"
#include "control/disturbance_observer.hpp"
#include "control/velocity_estimator.hpp"
#include "sim/robot_sim.hpp"

namespace {

using control::DisturbanceObserver;
using control::DisturbanceObserverParams;
using control::ObserverStatus;
using control::VectorQ;

constexpr double kDt = 1e-3;
const VectorQ kQ0 = (VectorQ() << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0).finished();
const VectorQ kOffset = (VectorQ() << 2.0, -3.0, 1.0, -1.5, 0.5, -0.3, 0.2).finished();

// The model's arm plus a constant joint torque `offset`, RK4 at 10 substeps per tick, the command held
// over the tick and applied `delay` ticks after it was given.
class OffsetArm {
 public:
  OffsetArm(const VectorQ& offset, int delay) : offset_(offset), delay_(delay) {
    for (VectorQ& c : queue_) c.setZero();
  }
  void step(const VectorQ& tau_cmd) {
    queue_[static_cast<std::size_t>(head_)] = tau_cmd;
    const VectorQ tau = queue_[static_cast<std::size_t>((head_ - delay_ + 8) % 8)] + offset_;
    head_ = (head_ + 1) % 8;
    const double h = kDt / 10;
    for (int k = 0; k < 10; ++k) {
      VectorQ a1, a2, a3, a4;
      const solver::RobotModel& r = solver::iiwa14_robot();
      r.forward_dynamics(q, v, tau, a1);
      r.forward_dynamics(q + 0.5 * h * v, v + 0.5 * h * a1, tau, a2);
      r.forward_dynamics(q + 0.5 * h * (v + 0.5 * h * a1), v + 0.5 * h * a2, tau, a3);
      r.forward_dynamics(q + h * (v + 0.5 * h * a2), v + h * a3, tau, a4);
      q += h / 6.0 * (v + 2.0 * (v + 0.5 * h * a1) + 2.0 * (v + 0.5 * h * a2) + (v + h * a3));
      v += h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
    }
  }
  VectorQ q = kQ0, v = VectorQ::Zero();

 private:
  VectorQ offset_;
  int delay_;
  std::array<VectorQ, 8> queue_;
  int head_ = 0;
};

// A joint PD around kQ0 with gravity, plus a 1 Hz swing on every joint (the arm moves: the observer
// must not mistake inertia, Coriolis or gravity terms for the offset).
VectorQ command(const VectorQ& q, const VectorQ& v, double t) {
  VectorQ g;
  solver::iiwa14_robot().gravity(q, g);
  const VectorQ kp = (VectorQ() << 200, 200, 100, 100, 50, 30, 20).finished();
  const VectorQ target = kQ0 + VectorQ::Constant(0.2 * std::sin(2.0 * M_PI * t));
  return g + kp.cwiseProduct(target - q) - 0.2 * kp.cwiseProduct(v);
}

DisturbanceObserverParams params(int delay = 0) {
  DisturbanceObserverParams p;
  p.enabled = true;
  p.bandwidth = 20.0;
  p.delay_ticks = delay;
  return p;
}

// Runs the arm with the observer for `ticks`; returns the largest error |d - offset| over the last `tail`.
double run(DisturbanceObserver& o, OffsetArm& arm, int ticks, int tail, const VectorQ& offset) {
  double worst = 0.0;
  for (int k = 0; k < ticks; ++k) {
    const double t = k * kDt;
    o.update(t, arm.q, arm.v);
    const VectorQ tau = command(arm.q, arm.v, t);
    o.record_command(tau);
    arm.step(tau);
    if (k >= ticks - tail) worst = std::max(worst, (o.estimate() - offset).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(DisturbanceObserver, ConvergesToAConstantTorqueOffsetOnAMovingArm) {
  DisturbanceObserver o(params(), solver::iiwa14_robot());
  OffsetArm arm(kOffset, 0);
  // 1 s = 20 time constants; the arm keeps swinging.
  EXPECT_LT(run(o, arm, 1000, 500, kOffset), 0.02);
  EXPECT_EQ(o.stats().saturated, 0u);
  EXPECT_EQ(o.stats().non_finite, 0u);
}

TEST(DisturbanceObserver, FollowsAStepWithTheTimeConstantOfItsBandwidth) {
  DisturbanceObserver o(params(), solver::iiwa14_robot());
  OffsetArm arm(kOffset, 0);
  // The first update comes with the second measurement (t = 1 ms): after 1/K = 50 ms of updates the
  // estimate is 1 - e^-1 of the step.
  run(o, arm, 51, 1, kOffset);
  const VectorQ fraction = o.estimate().cwiseQuotient(kOffset);
  for (int j = 0; j < 7; ++j) EXPECT_NEAR(fraction[j], 1.0 - std::exp(-1.0), 0.02) << "joint " << j;
}

TEST(DisturbanceObserver, UsesTheCommandAppliedThroughTheDelay) {
  // The arm applies each command one tick late (FRI): told so, the observer converges as without delay;
  // told 0, it pairs every interval with the wrong torque and is off by the swing's torque change.
  DisturbanceObserver right(params(1), solver::iiwa14_robot());
  OffsetArm arm1(kOffset, 1);
  const double err_right = run(right, arm1, 1000, 500, kOffset);
  DisturbanceObserver wrong(params(0), solver::iiwa14_robot());
  OffsetArm arm2(kOffset, 1);
  const double err_wrong = run(wrong, arm2, 1000, 500, kOffset);
  EXPECT_LT(err_right, 0.02);
  EXPECT_GT(err_wrong, 3.0 * err_right);
}

// The simulated robot whose gravity compensation is 3 % short (kuka_gravity_scale 0.97): the controller
// believes tau_cmd + g(q) acts, the arm gets tau_cmd + 0.97 g(q), so d = -0.03 g(q) at rest.
TEST(DisturbanceObserver, FindsTheRobotsGravityModelErrorOnTheSimulatedArm) {
  sim::SimConfig c;
  c.plant.kuka_gravity_scale = 0.97;
  sim::RobotSim s(c);
  s.reset(kQ0, VectorQ::Zero());
  DisturbanceObserver o(params(), solver::iiwa14_robot());
  const VectorQ kp = (VectorQ() << 200, 200, 100, 100, 50, 30, 20).finished();
  for (int k = 0; k < 1500; ++k) {
    const sim::Measurement& m = s.measurement();
    o.update(m.t, m.q, m.v);
    const VectorQ tau_cmd = kp.cwiseProduct(kQ0 - m.q) - 0.2 * kp.cwiseProduct(m.v);  // the robot adds g
    VectorQ g;
    solver::iiwa14_robot().gravity(m.q, g);
    o.record_command(tau_cmd + g);
    s.step(tau_cmd);
  }
  VectorQ g;
  solver::iiwa14_robot().gravity(s.q(), g);
  const VectorQ expected = -0.03 * g;
  EXPECT_LT((o.estimate() - expected).cwiseAbs().maxCoeff(), 1e-3 * g.cwiseAbs().maxCoeff())
      << "estimate " << o.estimate().transpose() << "\nexpected " << expected.transpose();
}

// Quantised positions (the iiwa preset's 2 pi / 2^19), velocity differentiated from them at 200 Hz: the
// estimate stays finite and within its bounds, unbiased (its mean over the last second within 0.05 N m of
// the offset) with an RMS error below 0.5 N m (the noise enters as K M dv: K = 20 rad/s, M up to a few
// kg m^2, dv the differentiated velocity's noise of a few mrad/s). Absurd noise saturates, counted.
TEST(DisturbanceObserver, StaysBoundedUnderSensorNoise) {
  for (const double noise : {0.0, 1e-2}) {
    DisturbanceObserver o(params(), solver::iiwa14_robot());
    OffsetArm arm(kOffset, 0);
    control::VelocityEstimator ve(200.0);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> n(0.0, 1.0);
    const double res = 2.0 * M_PI / (1 << 19);
    double outside = 0.0, sq = 0.0;
    VectorQ sum = VectorQ::Zero();
    for (int k = 0; k < 2000; ++k) {
      const double t = k * kDt;
      VectorQ qm = arm.q;
      for (int j = 0; j < 7; ++j) qm[j] = res * std::round((qm[j] + noise * n(rng)) / res);
      const VectorQ vm = ve.update(t, qm);
      o.update(t, qm, vm);
      ASSERT_TRUE(o.estimate().allFinite());
      outside = std::max(outside, (o.estimate().cwiseAbs() - o.params().max_torque).maxCoeff());
      const VectorQ tau = command(qm, vm, t);
      o.record_command(tau);
      arm.step(tau);
      if (k >= 1000) {
        sum += o.estimate() - kOffset;
        sq += (o.estimate() - kOffset).squaredNorm() / 7.0;
      }
    }
    EXPECT_LE(outside, 0.0) << "noise " << noise;
    if (noise == 0.0) {
      EXPECT_LT((sum / 1000.0).cwiseAbs().maxCoeff(), 0.05) << "mean error " << (sum / 1000.0).transpose();
      EXPECT_LT(std::sqrt(sq / 1000.0), 0.5);
      EXPECT_EQ(o.stats().saturated, 0u);
    } else {
      EXPECT_GT(o.stats().saturated, 0u) << "10 mrad of position noise must drive the estimate to its bounds";
    }
  }
}

TEST(DisturbanceObserver, NonFiniteResidualResetsTheEstimateToZero) {
  solver::LinearRobot r;  // a = u: tau = a
  DisturbanceObserver o(params(), r);
  o.update(0.0, VectorQ::Zero(), VectorQ::Zero());
  o.record_command(VectorQ::Zero());
  EXPECT_EQ(o.update(kDt, VectorQ::Zero(), VectorQ::Constant(1e-3)), ObserverStatus::Ok);  // a = 1: d = 1
  EXPECT_GT(o.estimate().minCoeff(), 0.0);
  o.record_command(VectorQ::Zero());
  r.nan_in_dynamics = true;
  EXPECT_EQ(o.update(2 * kDt, VectorQ::Zero(), VectorQ::Constant(2e-3)), ObserverStatus::NonFinite);
  EXPECT_TRUE(o.estimate().isZero());
  EXPECT_EQ(o.stats().non_finite, 1u);
  // A non-finite measurement: the estimate is reset too, and the next update waits for a finite pair.
  r.nan_in_dynamics = false;
  o.record_command(VectorQ::Zero());
  VectorQ bad = VectorQ::Zero();
  bad[2] = std::nan("");
  EXPECT_EQ(o.update(3 * kDt, VectorQ::Zero(), bad), ObserverStatus::NonFinite);
  o.record_command(VectorQ::Zero());
  EXPECT_EQ(o.update(4 * kDt, VectorQ::Zero(), VectorQ::Zero()), ObserverStatus::Waiting);
  EXPECT_TRUE(o.estimate().allFinite());
}

TEST(DisturbanceObserver, OnLinearDynamicsItIsTheFilteredResidual) {
  solver::LinearRobot r;  // a = u, so the residual is (v_k - v_{k-1}) / dt - tau exactly
  DisturbanceObserver o(params(), r);
  const double gamma = 1.0 - std::exp(-20.0 * kDt);
  o.update(0.0, VectorQ::Zero(), VectorQ::Zero());
  o.record_command(VectorQ::Constant(0.5));
  ASSERT_EQ(o.update(kDt, VectorQ::Zero(), VectorQ::Constant(2e-3)), ObserverStatus::Ok);  // a = 2, tau = 0.5
  EXPECT_NEAR(o.estimate()[0], gamma * 1.5, 1e-12);
}

TEST(DisturbanceObserver, UnknownTorquesAndGapsRestartTheDifferencing) {
  solver::LinearRobot r;
  DisturbanceObserver o(params(1), r);
  double t = 0.0;
  auto tick = [&](double dt = kDt) {
    t += dt;
    const ObserverStatus s = o.update(t, VectorQ::Zero(), VectorQ::Zero());
    o.record_command(VectorQ::Zero());
    return s;
  };
  EXPECT_EQ(tick(), ObserverStatus::Waiting);  // no previous measurement
  EXPECT_EQ(tick(), ObserverStatus::Waiting);  // the command applied over the interval is not known yet
  EXPECT_EQ(tick(), ObserverStatus::Ok);
  o.interrupt();  // e.g. a fallback tick: the guard's hold was applied
  EXPECT_EQ(tick(), ObserverStatus::Waiting);
  EXPECT_EQ(tick(), ObserverStatus::Waiting);
  EXPECT_EQ(tick(), ObserverStatus::Ok);
  EXPECT_EQ(tick(3 * kDt), ObserverStatus::Waiting);  // a gap of 3 ms (lost measurements)
  EXPECT_EQ(tick(), ObserverStatus::Ok);
  EXPECT_EQ(o.stats().restarts, 1u);
}

TEST(DisturbanceObserver, UpdatesDoNotAllocate) {
  DisturbanceObserver o(params(1), solver::iiwa14_robot());
  OffsetArm arm(kOffset, 1);
  const std::size_t n = testing_support::allocations_during([&] {
    for (int k = 0; k < 100; ++k) {
      o.update(k * kDt, arm.q, arm.v);
      o.record_command(VectorQ::Zero());
      if (k % 10 == 9) o.interrupt();
    }
  });
  EXPECT_EQ(n, 0u);
}

TEST(DisturbanceObserver, BadParametersAreNamed) {
  auto why = [](auto change) {
    DisturbanceObserverParams p = params();
    change(p);
    try {
      DisturbanceObserver o(p, solver::iiwa14_robot());
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(why([](auto& p) { p.bandwidth = -1.0; }).find("'bandwidth'"), std::string::npos);
  EXPECT_NE(why([](auto& p) { p.bandwidth = std::nan(""); }).find("'bandwidth'"), std::string::npos);
  EXPECT_NE(why([](auto& p) { p.delay_ticks = -1; }).find("'delay_ticks'"), std::string::npos);
  EXPECT_NE(why([](auto& p) { p.delay_ticks = 9; }).find("'delay_ticks'"), std::string::npos);
  EXPECT_NE(why([](auto& p) { p.max_torque[3] = 0.0; }).find("'max_torque'"), std::string::npos);
  EXPECT_NE(why([](auto& p) { p.control_dt = 0.0; }).find("'control_dt'"), std::string::npos);
  EXPECT_EQ(why([](auto&) {}), "accepted");
}

}  // namespace
