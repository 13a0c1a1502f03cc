// The offset-free MPC (MpcParams::observer, control/disturbance_observer.hpp): off, the controller's
// commands are bit for bit those of the controller without it, whatever its gains; on, the command is
// the nominal policy's torque minus the estimate, the ticks stay allocation-free, a fallback restarts the
// observer, and on a simulated robot whose gravity compensation is 3 % short the closed loop arrives
// closer to the targets than without it.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <solver/iiwa_robot.hpp>

#include "../support/alloc_counter.hpp"
#include "control/mpc.hpp"
#include "control/task_config.hpp"
#include "sim/robot_sim.hpp"

namespace {

using control::JointState;
using control::MpcController;
using control::MpcParams;
using control::VectorQ;

control::TaskConfig config() { return control::load_task_config(IIWA_DEFAULT_TASK); }

MpcParams with_observer(bool enabled, int delay = 0) {
  MpcParams p = config().mpc;
  p.observer.enabled = enabled;
  p.observer.delay_ticks = delay;
  return p;
}

// Runs the closed loop on the simulated robot for `ticks`; returns the end-effector error (mm) at every
// checkpoint passed, and the commands if `taus` is given.
std::vector<double> run(MpcController& c, const sim::SimConfig& sc, int ticks, std::vector<VectorQ>* taus = nullptr) {
  const control::TaskConfig task = config();
  sim::RobotSim robot(sc);
  robot.reset(task.initial.q, task.initial.v);
  EXPECT_TRUE(c.init(task.initial));
  std::vector<double> errors;
  long next = 0;
  for (int k = 0; k < ticks; ++k) {
    const sim::Measurement& m = robot.measurement();
    const double t = k * task.control_period_s;
    const task::Checkpoint cp = task.task->checkpoint(next);
    if (std::abs(t - cp.t) < 0.5 * task.control_period_s) {
      solver::Vector3 p;
      solver::iiwa14_robot().ee_position(robot.q(), p);
      errors.push_back(1e3 * (p - cp.target).norm());
      ++next;
    }
    VectorQ tau;
    EXPECT_EQ(c.tick(t, {m.q, m.v}, tau), control::TickStatus::Ok) << "tick " << k;
    if (taus) taus->push_back(tau);
    robot.step(tau);
  }
  return errors;
}

TEST(MpcObserver, OffTheCommandsAreBitForBitTheNominalControllers) {
  const control::TaskConfig task = config();
  MpcController nominal(task.mpc, solver::iiwa14_robot(), task.task);
  MpcParams off = task.mpc;
  off.observer.enabled = false;
  off.observer.bandwidth = 3.0;  // gains of a disabled observer change nothing
  off.observer.delay_ticks = 5;
  MpcController with_off(off, solver::iiwa14_robot(), task.task);
  EXPECT_EQ(with_off.observer(), nullptr);
  sim::SimConfig sc;
  std::vector<VectorQ> a, b;
  run(nominal, sc, 300, &a);
  run(with_off, sc, 300, &b);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) ASSERT_TRUE(a[k] == b[k]) << "tick " << k;
  // The positive control: on, the commands differ (the observer is wired in).
  MpcController on(with_observer(true), solver::iiwa14_robot(), task.task);
  std::vector<VectorQ> c;
  run(on, sc, 300, &c);
  EXPECT_FALSE(c.back() == a.back());
}

TEST(MpcObserver, TheCommandIsTheNominalTorqueMinusTheEstimate) {
  const control::TaskConfig task = config();
  MpcController c(with_observer(true), solver::iiwa14_robot(), task.task);
  sim::SimConfig sc;
  sc.plant.kuka_gravity_scale = 0.97;
  run(c, sc, 200);
  ASSERT_NE(c.observer(), nullptr);
  const control::MpcTickInfo& i = c.last_tick();
  EXPECT_GT(i.disturbance.norm(), 0.1);
  EXPECT_EQ(i.observer_status, control::ObserverStatus::Ok);
  EXPECT_LT((i.tau - (i.u0 - i.disturbance)).norm(), 1e-12);
  nlohmann::json j;
  c.report(j);
  EXPECT_EQ(j["disturbance_observer"]["updates"].get<std::uint64_t>(), 199u);
  EXPECT_EQ(j["disturbance_observer"]["estimate"].size(), 7u);
}

TEST(MpcObserver, TicksDoNotAllocateAndAFallbackRestartsTheObserver) {
  const control::TaskConfig task = config();
  MpcController c(with_observer(true, 1), solver::iiwa14_robot(), task.task);
  ASSERT_TRUE(c.init(task.initial));
  VectorQ tau;
  JointState x = task.initial;
  control::TickStatus bad_status = control::TickStatus::Ok;
  const auto n = testing_support::allocations_during([&] {
    for (int k = 0; k < 50; ++k) {
      x.q(0) = task.initial.q(0) + 1e-4 * k;
      c.tick(1e-3 * k, x, tau);
    }
    JointState bad = task.initial;
    bad.v(2) = std::nan("");
    bad_status = c.tick(0.050, bad, tau);
    c.tick(0.051, x, tau);
  });
  EXPECT_EQ(n, 0u);
  EXPECT_EQ(bad_status, control::TickStatus::Fallback);
  EXPECT_EQ(c.observer()->stats().restarts, 1u);
  EXPECT_TRUE(c.observer()->estimate().allFinite());
}

// The robot compensates only 97 % of gravity: without the observer the arm sags below the targets; with
// it the missing torque is estimated and the arrivals come close to the ideal robot's.
TEST(MpcObserver, OffsetFreeOnARobotWhoseGravityModelIsShort) {
  const control::TaskConfig task = config();
  sim::SimConfig sc;
  sc.plant.kuka_gravity_scale = 0.97;
  MpcController off(with_observer(false), solver::iiwa14_robot(), task.task);
  MpcController on(with_observer(true), solver::iiwa14_robot(), task.task);
  MpcController ideal(with_observer(false), solver::iiwa14_robot(), task.task);
  const std::vector<double> e_off = run(off, sc, 3001), e_on = run(on, sc, 3001);
  const std::vector<double> e_ideal = run(ideal, sim::SimConfig{}, 3001);
  ASSERT_EQ(e_off.size(), 3u);
  ASSERT_EQ(e_on.size(), 3u);
  for (std::size_t i = 1; i < 3; ++i) {  // after the first reach
    EXPECT_LT(e_on[i], 0.5 * e_off[i]) << "arrival " << i << ": on " << e_on[i] << " mm, off " << e_off[i] << " mm";
    EXPECT_LT(e_on[i], e_ideal[i] + 1.0) << "arrival " << i << ": ideal robot " << e_ideal[i] << " mm";
  }
}

TEST(MpcObserver, InvalidObserverParametersAreNamed) {
  MpcParams p = with_observer(true);
  p.observer.bandwidth = -5.0;
  EXPECT_STREQ(control::validate(p), "disturbance_observer");
  EXPECT_THROW((MpcController{p, solver::iiwa14_robot(), config().task}), std::invalid_argument);
  p.observer.enabled = false;  // an observer that is off is not checked (it does not exist)
  EXPECT_EQ(control::validate(p), nullptr);
}

}  // namespace
