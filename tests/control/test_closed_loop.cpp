// Closed-loop behaviour on the simulated arm (short runs; the full-length experiments are in
// tools/experiments): the paper's qualitative results must hold.
#include <gtest/gtest.h>

#include <closed_loop/closed_loop.hpp>

namespace {

shell::ProgramTask task(std::vector<std::string> sets = {}) { return shell::load_program_task(IIWA_DEFAULT_TASK, sets); }

closed_loop::RunResult run(const shell::ProgramTask& t, const char* controller, double duration) {
  closed_loop::RunOptions o;
  o.controller = controller;
  o.duration_s = duration;
  o.keep_log = true;
  return closed_loop::run(t, o);
}

// Tolerance 5 mm (the target). The converged OCP's own offset at an arrival is ~1 mm with the
// configured weight scale (posture regularisation and the velocity weight trade against the position
// term), the one-iteration MPC adds under 1 mm; 5 mm leaves room for integration/solver changes while a
// controller that stops short (6-7 mm with the reference scale 200, 10+ mm with a lagging warm start)
// fails.
TEST(ClosedLoop, ClosedLoopMpcReachesBothTargets) {
  const auto r = run(task(), "cl", 4.0);
  ASSERT_EQ(r.outcome, closed_loop::Outcome::Ok) << r.error;
  ASSERT_EQ(r.arrivals.size(), 4u);
  EXPECT_EQ(r.arrivals[0].target, 'a');
  EXPECT_EQ(r.arrivals[1].target, 'b');
  for (std::size_t i = 1; i < r.arrivals.size(); ++i)
    EXPECT_LT(r.arrivals[i].ee_error_mm, 5.0) << "arrival " << i << " at t = " << r.arrivals[i].t;
  EXPECT_EQ(r.fallback_ticks, 0);
  EXPECT_GT(r.joint_limit_margin, 0.0);
}

TEST(ClosedLoop, ClosedLoopCostsLessThanOpenLoop) {
  const auto t = task();
  const auto cl = run(t, "cl", 4.0);
  const auto ol = run(t, "ol", 4.0);
  ASSERT_EQ(cl.outcome, closed_loop::Outcome::Ok);
  ASSERT_EQ(ol.outcome, closed_loop::Outcome::Ok);
  EXPECT_LT(cl.running_cost, ol.running_cost);
  // The open loop tracks its own prediction with the PD; the closed loop re-plans from the measurement.
  EXPECT_GT(ol.tracking_error_mean, cl.tracking_error_mean);
}

// Saturation := mean over joints of the time average of |v_i| / v_max,i. Non-increasing from N = 4
// (120 ms) on. Below that (30-60 ms) the horizon is too short to see the target's weight grow: the arm
// barely moves (arrival errors of 15-30 cm) so it saturates less for the wrong reason; the experiments
// report those points too.
TEST(ClosedLoop, VelocitySaturationDoesNotGrowWithTheHorizon) {
  double previous = 1e9;
  for (int N : {4, 8, 12, 20, 30}) {
    const auto r = run(task({"ocp.horizon=" + std::to_string(N)}), "cl", 2.0);
    ASSERT_NE(r.outcome, closed_loop::Outcome::Error) << N;
    EXPECT_LE(r.velocity_saturation, previous * 1.0001) << "N = " << N;
    previous = r.velocity_saturation;
  }
}

// A 40 N, 0.1 s push in the middle of a motion. Recovered := every arrival after the push is still
// within 5 mm of its target. (Between arrivals the end-effector weight is ~e^-30: the arm is free in
// that phase, and after a push it takes a slightly different path to the same target, so the distance
// to the unpushed run is not the criterion; the experiments plot it.)
TEST(ClosedLoop, PushIsRecovered) {
  shell::ProgramTask t = task();
  const auto ref = run(t, "cl", 4.0);
  t.sim.has_push = true;
  t.sim.push = {2.4, 0.1, Eigen::Vector3d(0.0, 40.0, 0.0)};
  const auto pushed = run(t, "cl", 4.0);
  ASSERT_EQ(pushed.outcome, closed_loop::Outcome::Ok);
  double peak = 0.0;
  for (std::size_t i = 0; i < ref.log.size(); ++i) {
    const auto& a = ref.log[i];
    const auto& b = pushed.log[i];
    peak = std::max(peak, std::sqrt(std::pow(a.ee[0] - b.ee[0], 2) + std::pow(a.ee[1] - b.ee[1], 2) +
                                    std::pow(a.ee[2] - b.ee[2], 2)));
  }
  EXPECT_GT(peak, 1e-2);  // the push did move the arm (compliance), by more than a centimetre
  ASSERT_EQ(pushed.arrivals.size(), 4u);
  for (std::size_t i = 1; i < pushed.arrivals.size(); ++i)
    EXPECT_LT(pushed.arrivals[i].ee_error_mm, 5.0) << "arrival at t = " << pushed.arrivals[i].t;
}

TEST(ClosedLoop, TsidBaselineReachesTheTargets) {
  const auto r = run(task(), "tsid", 4.0);
  ASSERT_EQ(r.outcome, closed_loop::Outcome::Ok);
  ASSERT_EQ(r.arrivals.size(), 4u);
  EXPECT_EQ(r.fallback_ticks, 0);
  EXPECT_EQ(r.guard_trips, 0);
  for (std::size_t i = 1; i < r.arrivals.size(); ++i) EXPECT_LT(r.arrivals[i].ee_error_mm, 5.0);
  // The TSID baseline steps its target every half cycle: its torque jumps by up to ~100 N m in one
  // cycle there, and the guard's rate limit (20 N m per cycle) spreads those jumps over a few cycles.
  EXPECT_GT(r.guard_limited, 0);
}

// The command guard sits in every cycle; a normal run of the MPC never trips it nor needs its limits.
TEST(ClosedLoop, NormalMpcRunsNeverTouchTheGuard) {
  for (const char* c : {"cl", "ol"}) {
    const auto r = run(task(), c, 2.0);
    ASSERT_EQ(r.outcome, closed_loop::Outcome::Ok) << c;
    EXPECT_EQ(r.guard_trips, 0) << c;
    EXPECT_EQ(r.guard_limited, 0) << c;
  }
}

TEST(ClosedLoop, UnknownControllerIsAnError) {
  EXPECT_THROW(run(task(), "pid", 1.0), task::ConfigError);
}

// A pick-and-place run of 4 s on another arm: each arrival after the first within 5 mm, no fallback, no
// would-be safety stop, within the joint and velocity limits.
template <int N>
void expect_reaches_both_targets(const closed_loop::generic::RunResult<N>& r) {
  ASSERT_EQ(r.outcome, closed_loop::Outcome::Ok) << r.error;
  ASSERT_EQ(r.arrivals.size(), 4u);
  for (std::size_t i = 1; i < r.arrivals.size(); ++i)
    EXPECT_LT(r.arrivals[i].ee_error_mm, 5.0) << "arrival " << i << " at t = " << r.arrivals[i].t;
  EXPECT_EQ(r.fallback_ticks, 0);
  EXPECT_EQ(r.safety.episodes, 0u);
  EXPECT_GT(r.joint_limit_margin, 0.0);
  EXPECT_LT(r.max_velocity_ratio, 1.0);
}

}  // namespace

// The Panda (robot/tasks/panda_pick_place.yaml, iiwa-sim --robot panda): the same closed loop on another
// arm, each arrival after the first within 5 mm, no fallback, no would-be safety stop; the simulated arm
// and the controller are the Panda (its limits bound the velocity ratio).
TEST(ClosedLoop, ThePandaReachesBothTargets) {
  const shell::ProgramTask t = shell::load_program_task(PANDA_TASK, {}, robots::get("panda"));
  ASSERT_EQ(t.sim.config.robot, &robots::get("panda"));
  const auto r = run(t, "cl", 4.0);
  expect_reaches_both_targets(r);
}

// The UR5 (robot/tasks/ur5_pick_place.yaml, iiwa-sim --robot ur5): the 6-joint closed loop, each arrival
// after the first within 5 mm, no fallback, no would-be safety stop; the simulated arm, the guard and the
// controller are the UR5's (its limits bound the velocity ratio).
TEST(ClosedLoop, TheUr5ReachesBothTargets) {
  const robots::Robot& ur5 = robots::get("ur5");
  const shell::generic::ProgramTask<6> t = shell::generic::load_program_task<6>(UR5_TASK, {}, ur5);
  ASSERT_EQ(t.sim.config.robot, &ur5);
  closed_loop::generic::RunOptions<6> o;
  o.controller = "cl";
  o.duration_s = 4.0;
  const closed_loop::generic::RunResult<6> r = closed_loop::generic::run(t, o);
  expect_reaches_both_targets(r);
  ASSERT_EQ(r.log.size(), 4000u);
  EXPECT_NE(closed_loop::generic::log_csv(r).find(",q6,v1,"), std::string::npos);
}

