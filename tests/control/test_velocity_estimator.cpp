// The joint-velocity estimate of a loop that measures positions only (FRI; the simulated arm with
// sim.velocity_cutoff_hz): the raw difference is exact on a uniform motion, the filter has the exact
// first-order step response of its discretisation, tracks the simulated arm's true velocity through
// quantised positions, and restarts on gaps and non-finite samples.
#include <gtest/gtest.h>

#include <cmath>

#include "control/velocity_estimator.hpp"
#include "sim/robot_sim.hpp"

namespace {

using control::VectorQ;

TEST(VelocityEstimator, RawDifferenceIsExactOnAUniformMotion) {
  control::VelocityEstimator e(0.0);
  const VectorQ v = VectorQ::LinSpaced(-1.0, 1.0);
  EXPECT_TRUE(e.update(0.0, VectorQ::Zero()).isZero());  // one sample: no estimate yet
  for (int k = 1; k < 10; ++k) EXPECT_LT((e.update(1e-3 * k, 1e-3 * k * v) - v).norm(), 1e-9);
}

TEST(VelocityEstimator, FilterStepResponseIsTheExactFirstOrderDiscretisation) {
  const double fc = 50.0, dt = 1e-3;
  control::VelocityEstimator e(fc);
  const VectorQ v = VectorQ::Constant(0.5);
  e.update(0.0, VectorQ::Zero());
  VectorQ q = VectorQ::Zero();
  for (int k = 1; k <= 20; ++k) {
    q += dt * v;
    const double expected = 0.5 * (1.0 - std::exp(-2.0 * M_PI * fc * dt * k));
    EXPECT_NEAR(e.update(dt * k, q)(0), expected, 1e-9) << k;
  }
}

TEST(VelocityEstimator, TracksTheSimulatedArmThroughQuantisedPositions) {
  sim::SimConfig c;
  c.encoder_resolution = 1e-6;
  sim::RobotSim s(c);
  s.reset((VectorQ() << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0).finished(), VectorQ::Constant(0.4));
  control::VelocityEstimator e(100.0);
  for (int k = 0; k < 100; ++k) {
    e.update(s.measurement().t, s.measurement().q);
    s.step(VectorQ::Zero());
  }
  e.update(s.measurement().t, s.measurement().q);
  // a first-order filter lags by ~1/(2 pi fc) + dt/2 ~ 2 ms: the velocity barely changes in that time
  EXPECT_LT((e.velocity() - s.v()).norm(), 0.05 * s.v().norm());
}

TEST(VelocityEstimator, GapsAndNonFiniteSamplesRestartTheEstimate) {
  control::VelocityEstimator e(0.0, 0.1);
  const VectorQ v = VectorQ::Constant(1.0);
  e.update(0.0, VectorQ::Zero());
  EXPECT_FALSE(e.update(1e-3, 1e-3 * v).isZero());
  EXPECT_TRUE(e.update(0.5, 0.5 * v).isZero());  // a 0.5 s gap: implausible, restart
  EXPECT_FALSE(e.update(0.501, 0.501 * v).isZero());
  VectorQ bad = v;
  bad(3) = NAN;
  EXPECT_TRUE(e.update(0.502, bad).isZero());
  EXPECT_TRUE(e.update(0.503, 0.503 * v).isZero());  // first good sample after the reset
  EXPECT_TRUE(e.update(0.503, 0.504 * v).isZero());  // zero dt: no estimate
}

}  // namespace
