// Solver logic on the LinearRobot mock: every status, bad input leaves the solution untouched,
// NonFinite keeps the last good trajectory, the feasibility-driven rollout closes gaps by (1 - alpha),
// zero allocations in solve() and the setters.
#include <gtest/gtest.h>

#include <limits>

#include "../support/alloc_counter.hpp"
#include "lq_fixture.hpp"
#include <control/task_costs.hpp>
#include <task/pick_place.hpp>

using namespace solver;
using namespace lqtest;

namespace {

struct Snapshot {
  std::vector<VectorX> xs;
  std::vector<VectorU> us;
  std::vector<VectorU> k;
  std::vector<MatrixUX> K;
  explicit Snapshot(const FddpSolver& s) : xs(s.xs().begin(), s.xs().end()), us(s.us().begin(), s.us().end()) {
    for (int t = 0; t < s.horizon(); ++t) {
      k.push_back(s.feedforward(t));
      K.push_back(s.feedback(t));
    }
  }
  bool same_trajectory(const FddpSolver& s) const {
    for (std::size_t i = 0; i < xs.size(); ++i)
      if (xs[i] != s.xs()[i]) return false;
    for (std::size_t i = 0; i < us.size(); ++i)
      if (us[i] != s.us()[i]) return false;
    return true;
  }
  bool same_policy(const FddpSolver& s) const {
    for (int t = 0; t < s.horizon(); ++t)
      if (k[static_cast<std::size_t>(t)] != s.feedforward(t) || K[static_cast<std::size_t>(t)] != s.feedback(t))
        return false;
    return true;
  }
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

TEST(Status, NotInitialised) {
  const LinearRobot robot = make_robot();
  FddpSolver s(robot);
  EXPECT_EQ(s.solve(), Status::NotInitialised);
  EXPECT_EQ(s.set_x0(VectorX::Zero()), Status::NotInitialised);
}

namespace {

// Each invalid problem is refused by init, which keeps the horizon, trajectory and policy of the
// solve before (`before`).
void expect_invalid_problems_rejected(FddpSolver& s, const OcpProblem& good, const Snapshot& before) {
  auto bad = std::make_unique<OcpProblem>(good);
  auto expect_rejected = [&](const char* what) {
    EXPECT_EQ(s.init(*bad), Status::InvalidInput) << what;
    EXPECT_EQ(s.horizon(), 8) << what;
    EXPECT_TRUE(before.same_trajectory(s)) << what;
    EXPECT_TRUE(before.same_policy(s)) << what;
    *bad = good;
  };
  bad->N = 0;
  expect_rejected("N = 0");
  bad->N = kMaxHorizon + 1;
  expect_rejected("N > capacity");
  bad->dt = 0.0;
  expect_rejected("dt = 0");
  bad->dt = -0.01;
  expect_rejected("dt < 0");
  bad->dt = kNaN;
  expect_rejected("dt NaN");
  bad->x0(3) = kNaN;
  expect_rejected("x0 NaN");
  bad->x0(12) = std::numeric_limits<double>::infinity();
  expect_rejected("x0 inf");
  bad->running(2).state_weight = kNaN;
  expect_rejected("weight NaN");
  bad->running(2).ee_position_weight = -1.0;
  expect_rejected("negative weight");
  bad->terminal().ee_position_target(1) = kNaN;
  expect_rejected("target NaN");
  bad->running(0).state_ref(4) = std::numeric_limits<double>::infinity();
  expect_rejected("reference inf");
  bad->running(3).limits_lower(5) = 1.0;
  bad->running(3).limits_upper(5) = 0.5;
  expect_rejected("state limits lower > upper");
  bad->has_torque_limits = true;
  bad->u_lower.setConstant(1.0);
  bad->u_upper.setConstant(-1.0);
  expect_rejected("torque limits lower > upper");
}

// Invalid options are refused by init and by set_options.
void expect_invalid_options_rejected(FddpSolver& s, const OcpProblem& good) {
  SolverOptions opt;
  opt.stop_threshold = -1.0;
  EXPECT_EQ(s.init(good, opt), Status::InvalidInput);
  opt = SolverOptions{};
  opt.reg_max = 1e-12;
  EXPECT_EQ(s.set_options(opt), Status::InvalidInput);
}

// The setters and warm starts refuse bad nodes, non-finite values and wrong lengths.
void expect_invalid_setter_arguments_rejected(FddpSolver& s, const OcpProblem& good) {
  EXPECT_EQ(s.set_x0(VectorX::Constant(kNaN)), Status::InvalidInput);
  EXPECT_EQ(s.set_ee_position(9, 1.0, Vector3::Zero()), Status::InvalidInput);
  EXPECT_EQ(s.set_ee_position(-1, 1.0, Vector3::Zero()), Status::InvalidInput);
  EXPECT_EQ(s.set_ee_position(3, kNaN, Vector3::Zero()), Status::InvalidInput);
  EXPECT_EQ(s.set_ee_position(3, 1.0, Vector3::Constant(kNaN)), Status::InvalidInput);
  EXPECT_EQ(s.set_ee_velocity_weight(3, -2.0), Status::InvalidInput);
  NodeCosts nc = good.node(1);
  nc.control_weight = kNaN;
  EXPECT_EQ(s.set_node_costs(1, nc), Status::InvalidInput);
  std::vector<VectorX> xs(9, VectorX::Zero());
  std::vector<VectorU> us(8, VectorU::Zero());
  EXPECT_EQ(s.solve(std::span<const VectorX>(xs.data(), 8), us, false), Status::InvalidInput);
  EXPECT_EQ(s.solve(xs, std::span<const VectorU>(us.data(), 7), false), Status::InvalidInput);
  xs[4](0) = kNaN;
  EXPECT_EQ(s.solve(xs, us, false), Status::InvalidInput);
  xs[4](0) = 0.0;
  us[7](6) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(s.solve(xs, us, false), Status::InvalidInput);
}

}  // namespace

TEST(Status, InvalidProblemsAreRejectedAndChangeNothing) {
  const LinearRobot robot = make_robot();
  const auto good = make_problem(8);
  FddpSolver s(robot);
  ASSERT_EQ(s.init(*good), Status::Ok);
  ASSERT_EQ(s.solve(), Status::Converged);
  const Snapshot before(s);
  const double cost = s.info().cost;

  expect_invalid_problems_rejected(s, *good, before);
  expect_invalid_options_rejected(s, *good);
  expect_invalid_setter_arguments_rejected(s, *good);
  EXPECT_TRUE(before.same_trajectory(s));
  EXPECT_TRUE(before.same_policy(s));
  EXPECT_EQ(s.info().cost, cost);
  EXPECT_EQ(s.problem().x0, good->x0);
}

TEST(Status, MaxIterationsAndTimeout) {
  const LinearRobot robot = make_robot();
  const auto pr = make_problem(8);
  FddpSolver s(robot);
  ASSERT_EQ(s.init(*pr), Status::Ok);
  EXPECT_EQ(s.solve(1), Status::MaxIterations);
  EXPECT_EQ(s.info().iterations, 1);
  SolverOptions opt;
  opt.time_limit_s = 1e-9;
  ASSERT_EQ(s.init(*pr, opt), Status::Ok);
  EXPECT_EQ(s.solve(), Status::Timeout);
  EXPECT_EQ(s.info().iterations, 1);
  opt.time_limit_s = 10.0;
  ASSERT_EQ(s.set_options(opt), Status::Ok);
  EXPECT_EQ(s.solve(), Status::Converged);
}

TEST(Status, NonFiniteRolloutKeepsTheTrajectory) {
  LinearRobot robot = make_robot();
  const auto pr = make_problem(8);
  FddpSolver s(robot);
  ASSERT_EQ(s.init(*pr), Status::Ok);
  ASSERT_EQ(s.solve(1), Status::MaxIterations);
  const Snapshot before(s);
  robot.nan_in_dynamics = true;  // every trial rollout diverges
  EXPECT_EQ(s.solve(), Status::NonFinite);
  EXPECT_TRUE(before.same_trajectory(s));
  for (int t = 0; t < s.horizon(); ++t) {
    EXPECT_TRUE(s.feedforward(t).allFinite());
    EXPECT_TRUE(s.feedback(t).allFinite());
  }
  robot.nan_in_dynamics = false;
  EXPECT_EQ(s.solve(), Status::Converged);
}

TEST(Status, NonFiniteWarmStartKeepsThePreviousSolution) {
  const LinearRobot robot = make_robot();
  const auto pr = make_problem(8);
  FddpSolver s(robot);
  ASSERT_EQ(s.init(*pr), Status::Ok);
  ASSERT_EQ(s.solve(), Status::Converged);
  const Snapshot before(s);
  std::vector<VectorX> xs(9, VectorX::Constant(1e200));  // finite, but the cost overflows
  std::vector<VectorU> us(8, VectorU::Zero());
  EXPECT_EQ(s.solve(xs, us, false), Status::NonFinite);
  EXPECT_TRUE(before.same_trajectory(s));
  EXPECT_TRUE(before.same_policy(s));
}

TEST(Status, LineSearchFailedWithWrongDerivatives) {
  LinearRobot robot = make_robot();
  robot.derivative_scale = -1.0;  // the model claims the opposite effect of the torques
  auto pr = make_problem(8, false);
  for (int k = 0; k < pr->N; ++k) pr->running(k).control_weight = 0.0;
  FddpSolver s(robot);
  ASSERT_EQ(s.init(*pr), Status::Ok);
  std::vector<VectorX> xs(9, pr->x0);
  std::vector<VectorU> us(8, VectorU::Zero());
  // make the warm start a rollout (feasible)
  for (int k = 0; k < 8; ++k) running_calc(robot, pr->node(k), pr->dt, xs[static_cast<std::size_t>(k)], us[static_cast<std::size_t>(k)], xs[static_cast<std::size_t>(k + 1)]);
  const double J0 = trajectory_cost(robot, *pr, xs, us);
  EXPECT_EQ(s.solve(xs, us, true), Status::LineSearchFailed);
  EXPECT_EQ(s.info().preg, s.options().reg_max);
  EXPECT_LE(s.info().cost, J0);
  for (const IterationRecord& r : s.iteration_log()) EXPECT_LE(r.cost, r.cost_before);
}

TEST(Status, RegularisationLimitWhenQuuOverflows) {
  LinearRobot robot = make_robot();
  robot.B = 1e160 * MatrixQ::Identity();  // Fu^T Vxx Fu overflows: the backward pass cannot succeed
  const auto pr = make_problem(8, false);
  FddpSolver s(robot);
  ASSERT_EQ(s.init(*pr), Status::Ok);
  std::vector<VectorX> xs(9, pr->x0);
  std::vector<VectorU> us(8, VectorU::Zero());
  EXPECT_EQ(s.solve(xs, us, false), Status::RegularisationLimit);
  EXPECT_EQ(s.info().preg, s.options().reg_max);
  EXPECT_EQ(s.info().iterations, 0);
}

TEST(Gaps, FeasibilityDrivenRolloutScalesTheGaps) {
  const LinearRobot robot = make_robot();
  const auto pr = make_problem(10);
  FddpSolver s(robot);
  ASSERT_EQ(s.init(*pr), Status::Ok);
  std::vector<VectorX> xs(11);
  std::vector<VectorU> us(10, VectorU::Constant(0.3));
  for (int k = 0; k <= 10; ++k) xs[static_cast<std::size_t>(k)] = VectorX::Constant(0.05 * k - 0.2);
  ASSERT_EQ(s.solve(xs, us, false, 0), Status::MaxIterations);  // evaluate only
  ASSERT_TRUE(s.backward_pass());
  const double alpha = 0.25;
  ASSERT_TRUE(s.forward_pass(alpha));
  const auto xt = s.trial_xs();
  const auto ut = s.trial_us();
  // the trial's own gaps are (1 - alpha) times the current ones
  EXPECT_LT(((pr->x0 - xt[0]) - (1 - alpha) * s.gap(0)).norm(), 1e-12);
  EXPECT_GT(s.gap(0).norm(), 0.1);
  for (int k = 0; k < 10; ++k) {
    VectorX xn;
    running_calc(robot, pr->node(k), pr->dt, xt[static_cast<std::size_t>(k)], ut[static_cast<std::size_t>(k)], xn);
    EXPECT_LT(((xn - xt[static_cast<std::size_t>(k + 1)]) - (1 - alpha) * s.gap(k + 1)).norm(), 1e-12) << k;
    EXPECT_GT(s.gap(k + 1).norm(), 1e-3);
  }
}

TEST(Allocations, CounterWorks) {
  static std::vector<int>* volatile sink = nullptr;
  testing_support::AllocationScope scope;
  sink = new std::vector<int>(100);
  const long n = scope.stop();
  delete sink;
  EXPECT_GE(n, 1);
}

TEST(Allocations, NoneDuringSolvesSettersAndPhases) {
  const LinearRobot robot = make_robot();
  auto pr = make_problem(20);
  pr->has_torque_limits = true;
  pr->u_lower.setConstant(-2.0);
  pr->u_upper.setConstant(2.0);
  FddpSolver s(robot);
  ASSERT_EQ(s.init(*pr), Status::Ok);
  std::vector<VectorX> xs(21, pr->x0);
  std::vector<VectorU> us(20, VectorU::Zero());
  task::PickPlaceParams pp;
  pp.target_a = Vector3(0.3, 0.1, 0.5);
  pp.target_b = Vector3(-0.2, 0.1, 0.6);
  const task::PickPlaceTask pick_place(pp);
  testing_support::AllocationScope scope;
  Status st1 = s.solve(xs, us, false);
  Status st2 = s.solve(3);
  for (int tick = 0; tick < 20; ++tick) {
    VectorX x1;
    running_calc(robot, s.problem().node(0), s.problem().dt, s.problem().x0, s.us()[0], x1);
    s.set_x0(x1);
    s.shift_warm_start();
    control::set_task_costs(s, pick_place, 0.05 * tick);
    s.solve(1);
  }
  s.calc();
  s.compute_derivatives();
  s.backward_pass();
  s.forward_pass(0.5);
  s.set_ee_position(3, 2.0, Vector3(0.1, 0.2, 0.3));
  s.set_node_costs(4, pr->node(4));
  const long n = scope.stop();
  EXPECT_EQ(n, 0);
  EXPECT_TRUE(st1 == Status::Converged || st1 == Status::MaxIterations) << to_string(st1);
  EXPECT_NE(st2, Status::NonFinite);
}
