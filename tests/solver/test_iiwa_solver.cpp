// FDDP on the iiwa 14: zero allocations (cold solve, MPC ticks, box-FDDP, weight updates), monotone cost
// on a feasible start, gaps closing from an infeasible warm start, box-FDDP bounds and optimality,
// inactive bounds = unconstrained, warm-started ticks under the time-varying weights of a task.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../support/alloc_counter.hpp"
#include "solver/iiwa_robot.hpp"
#include "solver/node.hpp"
#include <control/task_costs.hpp>
#include <task/pick_place.hpp>
#include "solver/problem_json.hpp"
#include "solver/reach.hpp"

using namespace solver;

namespace {

const RobotModel& robot() { return iiwa14_robot(); }

struct Guess {
  std::vector<VectorX> xs;
  std::vector<VectorU> us;
};
Guess quasi_static(const OcpProblem& p) {
  VectorU g;
  robot().gravity(p.x0.head<kNq>(), g);
  return {std::vector<VectorX>(static_cast<std::size_t>(p.N + 1), p.x0), std::vector<VectorU>(static_cast<std::size_t>(p.N), g)};
}
void rollout(const OcpProblem& p, Guess& g) {
  g.xs[0] = p.x0;
  for (int k = 0; k < p.N; ++k) {
    const auto i = static_cast<std::size_t>(k);
    running_calc(robot(), p.node(k), p.dt, g.xs[i], g.us[i], g.xs[i + 1]);
  }
}
double rollout_cost(const OcpProblem& p, const std::vector<VectorU>& us) {
  VectorX x = p.x0;
  double J = 0.0;
  for (int k = 0; k < p.N; ++k) {
    VectorX xn;
    J += running_calc(robot(), p.node(k), p.dt, x, us[static_cast<std::size_t>(k)], xn);
    x = xn;
  }
  return J + terminal_calc(robot(), p.node(p.N), x);
}

}  // namespace

TEST(IiwaSolver, NoAllocationsInSolvesTicksAndUpdates) {
  for (bool box : {false, true}) {
    ReachOptions o;
    o.gravity_q_and_velocity = true;
    auto p = make_reach_problem(o);
    if (box) {
      p->has_torque_limits = true;
      p->u_lower << -2, -40, -1.5, -1, -0.4, -0.2, -0.1;
      p->u_upper << 2, 40, 1.5, 1, 0.4, 0.2, 0.1;
    }
    FddpSolver s(robot());
    ASSERT_EQ(s.init(*p), Status::Ok);
    const Guess g = quasi_static(*p);
    task::PickPlaceParams pp;
    pp.target_a = Vector3(0.45, 0.15, 1.0);
    pp.target_b = Vector3(0.45, -0.15, 1.0);
    const task::PickPlaceTask pick_place(pp);
    testing_support::AllocationScope scope;
    const Status cold = s.solve(g.xs, g.us, false);
    int non_finite = 0;
    for (int tick = 0; tick < 30; ++tick) {
      VectorX x1;
      running_calc(robot(), s.problem().node(0), s.problem().dt, s.problem().x0, s.us()[0], x1);
      s.set_x0(x1);
      s.shift_warm_start();
      control::set_task_costs(s, pick_place, 0.03 * tick);
      non_finite += s.solve(1) == Status::NonFinite ? 1 : 0;
    }
    const long n = scope.stop();
    EXPECT_EQ(n, 0) << "box " << box;
    EXPECT_EQ(non_finite, 0);
    EXPECT_TRUE(cold == Status::Converged || cold == Status::MaxIterations) << to_string(cold);
  }
}

TEST(IiwaSolver, CostDecreasesMonotonicallyFromAFeasibleStart) {
  for (bool gravq : {false, true}) {
    ReachOptions o;
    o.gravity_q_and_velocity = gravq;
    auto p = make_reach_problem(o);
    FddpSolver s(robot());
    ASSERT_EQ(s.init(*p), Status::Ok);
    Guess g = quasi_static(*p);
    rollout(*p, g);
    ASSERT_EQ(s.solve(g.xs, g.us, true), Status::Converged);
    const auto log = s.iteration_log();
    ASSERT_GE(log.size(), 4u);
    int decreases = 0;
    for (const IterationRecord& r : log) {
      EXPECT_LE(r.cost, r.cost_before);
      EXPECT_EQ(r.gap_norm, 0.0);
      decreases += r.cost < r.cost_before ? 1 : 0;
    }
    EXPECT_GE(decreases, 3);
    EXPECT_LT(s.info().cost, log.front().cost_before * 0.5);
  }
}

TEST(IiwaSolver, GapsCloseFromAnInfeasibleWarmStart) {
  auto p = make_reach_problem({});
  FddpSolver s(robot());
  ASSERT_EQ(s.init(*p), Status::Ok);
  Guess g = quasi_static(*p);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  for (std::size_t k = 1; k < g.xs.size(); ++k)
    for (int i = 0; i < kNx; ++i) g.xs[k](i) += 0.3 * d(rng);
  for (auto& u : g.us)
    for (int i = 0; i < kNu; ++i) u(i) += 3.0 * d(rng);
  SolverOptions opt;
  opt.max_iterations = 200;
  ASSERT_EQ(s.init(*p, opt), Status::Ok);
  ASSERT_EQ(s.solve(g.xs, g.us, false), Status::Converged);
  const auto log = s.iteration_log();
  ASSERT_GE(log.size(), 2u);
  EXPECT_GT(log.front().gap_norm, 0.1);
  for (std::size_t i = 1; i < log.size(); ++i) EXPECT_LE(log[i].gap_norm, log[i - 1].gap_norm + 1e-12);
  EXPECT_EQ(log.back().gap_norm, 0.0);
  EXPECT_TRUE(s.info().is_feasible);
  // the trajectory is a rollout of its controls from x0
  Guess r{std::vector<VectorX>(s.xs().begin(), s.xs().end()), std::vector<VectorU>(s.us().begin(), s.us().end())};
  const std::vector<VectorX> xs = r.xs;
  rollout(*p, r);
  for (std::size_t k = 0; k < xs.size(); ++k) EXPECT_LT((xs[k] - r.xs[k]).norm(), 1e-12);
  EXPECT_NEAR(s.info().cost, 0.040277907051555456, 1e-6 * 0.0403);  // the reference optimum
}

// Worst violation of the projected-gradient (KKT) conditions of the single-shooting cost at us.
static double kkt_violation(const OcpProblem& p, const std::vector<VectorU>& us) {
  const double h = 1e-6;
  double worst = 0.0;
  for (int k = 0; k < p.N; ++k) {
    for (int i = 0; i < kNu; ++i) {
      auto up = us, dn = us;
      up[static_cast<std::size_t>(k)](i) += h;
      dn[static_cast<std::size_t>(k)](i) -= h;
      const double g = (rollout_cost(p, up) - rollout_cost(p, dn)) / (2 * h);
      const double u = us[static_cast<std::size_t>(k)](i);
      if (u == p.u_lower(i)) {
        worst = std::max(worst, -g);
      } else if (u == p.u_upper(i)) {
        worst = std::max(worst, g);
      } else {
        worst = std::max(worst, std::abs(g));
      }
    }
  }
  return worst;
}

TEST(IiwaSolver, BoxFddpRespectsTheBoundsAndIsOptimal) {
  auto p = make_reach_problem({});
  FddpSolver free_s(robot());
  ASSERT_EQ(free_s.init(*p), Status::Ok);
  Guess g = quasi_static(*p);
  ASSERT_EQ(free_s.solve(g.xs, g.us, false), Status::Converged);
  VectorU lo = VectorU::Constant(1e9), hi = VectorU::Constant(-1e9);
  for (const VectorU& u : free_s.us()) {
    lo = lo.cwiseMin(u);
    hi = hi.cwiseMax(u);
  }
  p->has_torque_limits = true;
  p->u_lower = lo + 0.25 * (hi - lo);
  p->u_upper = hi - 0.25 * (hi - lo);
  p->u_lower(1) = -60.0;  // keep the gravity-loaded shoulder feasible
  p->u_upper(1) = 0.0;
  // The unconstrained solution violates these bounds.
  EXPECT_GT(kkt_violation(*p, std::vector<VectorU>(free_s.us().begin(), free_s.us().end())), 1e-3);
  for (bool crocoddyl_warm_start : {true, false}) {
    SCOPED_TRACE(crocoddyl_warm_start);
    FddpSolver s(robot());
    SolverOptions opt;
    opt.max_iterations = 500;
    opt.box_qp_crocoddyl_warm_start = crocoddyl_warm_start;
    if (!crocoddyl_warm_start) opt.box_qp_th_grad = 1e-10;
    ASSERT_EQ(s.init(*p, opt), Status::Ok);
    EXPECT_EQ(s.solve(g.xs, g.us, false), Status::Converged);
    int at_bound = 0;
    for (const VectorU& u : s.us()) {
      EXPECT_TRUE((u.array() >= p->u_lower.array()).all());
      EXPECT_TRUE((u.array() <= p->u_upper.array()).all());
      at_bound += static_cast<int>(((u.array() == p->u_lower.array()) || (u.array() == p->u_upper.array())).count());
    }
    EXPECT_GT(at_bound, 10);
    EXPECT_GT(s.info().cost, free_s.info().cost);
    // Projected-gradient optimality, with the solver's resolved problem (gravity_q0 reference). The
    // stopping test bounds the expected decrease (1e-9), not the gradient: measured 3.6e-6 (Crocoddyl's
    // warm start) and 1.0e-5 (sign-correct, QP at 1e-10); the unconstrained solution violates it by > 1e-3.
    const double kkt = kkt_violation(s.problem(), std::vector<VectorU>(s.us().begin(), s.us().end()));
    EXPECT_LT(kkt, 3e-5);
  }
}

TEST(IiwaSolver, BoxFddpWithInactiveBoundsEqualsFddp) {
  // The effort limits of the URDF are never reached on the reach problem: box-FDDP must take FDDP's steps,
  // with Crocoddyl's box-QP settings (warm start +k, |g_f| <= 1e-5) and with the sign-correct warm start.
  // (The box-QP always takes a Newton step before its stopping test, so a wrong-signed warm start costs one
  // QP iteration, not a wrong step; with the test before the step, the steps flip-flopped once |Qu| < 1e-5
  // and the 1e-9 stopping test was never met.)
  auto p = make_reach_problem({});
  FddpSolver a(robot());
  ASSERT_EQ(a.init(*p), Status::Ok);
  const Guess g = quasi_static(*p);
  ASSERT_EQ(a.solve(g.xs, g.us, false), Status::Converged);
  const Iiwa14Limits& lim = iiwa14_limits();
  p->has_torque_limits = true;
  for (int i = 0; i < kNu; ++i) {
    p->u_lower(i) = -lim.effort[static_cast<std::size_t>(i)];
    p->u_upper(i) = lim.effort[static_cast<std::size_t>(i)];
  }
  for (bool crocoddyl_warm_start : {true, false}) {
    SCOPED_TRACE(crocoddyl_warm_start);
    FddpSolver b(robot());
    SolverOptions opt;
    opt.box_qp_crocoddyl_warm_start = crocoddyl_warm_start;
    ASSERT_EQ(b.init(*p, opt), Status::Ok);
    ASSERT_EQ(b.solve(g.xs, g.us, false), Status::Converged);
    EXPECT_EQ(a.info().iterations, b.info().iterations);
    EXPECT_NEAR(a.info().cost, b.info().cost, 1e-12 * a.info().cost);
    EXPECT_NEAR(a.info().stop, b.info().stop, 1e-6 * a.info().stop);
    for (int k = 0; k < p->N; ++k) EXPECT_LT((a.us()[static_cast<std::size_t>(k)] - b.us()[static_cast<std::size_t>(k)]).norm(), 1e-9);
  }
}

TEST(IiwaSolver, ReusingRolloutDerivativesChangesNothing) {
  // The kept dynamics derivatives are those the derivative phase would compute: every iterate, cost and
  // policy agrees with and without the reuse, in cold solves and in shifted MPC ticks. (Not bitwise: the
  // alpha = 1 rollout takes the next state from the ABA-derivatives pass instead of ABA, a 1e-16
  // difference; a stale linearisation would show up many orders of magnitude above the tolerances.)
  ReachOptions o;
  o.gravity_q_and_velocity = true;
  auto p = make_reach_problem(o);
  SolverOptions on, off;
  off.reuse_rollout_derivatives = false;
  FddpSolver a(robot()), b(robot());
  ASSERT_EQ(a.init(*p, on), Status::Ok);
  ASSERT_EQ(b.init(*p, off), Status::Ok);
  const Guess g = quasi_static(*p);
  EXPECT_EQ(a.solve(g.xs, g.us, false), Status::Converged);
  EXPECT_EQ(b.solve(g.xs, g.us, false), Status::Converged);
  EXPECT_EQ(a.info().iterations, b.info().iterations);
  EXPECT_NEAR(a.info().cost, b.info().cost, 1e-13 * b.info().cost);
  task::PickPlaceParams pp;
  pp.target_a = Vector3(0.45, 0.15, 1.0);
  pp.target_b = Vector3(0.40, -0.20, 0.9);
  const task::PickPlaceTask pick_place(pp);
  for (int tick = 0; tick < 40; ++tick) {
    for (FddpSolver* s : {&a, &b}) {
      VectorX x1;
      running_calc(robot(), s->problem().node(0), s->problem().dt, s->problem().x0, s->us()[0], x1);
      ASSERT_EQ(s->set_x0(x1), Status::Ok);
      if (tick % 3 != 2) s->shift_warm_start();  // mix shifted and unshifted ticks
      ASSERT_EQ(control::set_task_costs(*s, pick_place, 0.03 * tick), Status::Ok);
      s->solve(tick % 5 == 4 ? 3 : 1);
    }
    ASSERT_EQ(a.info().status, b.info().status) << tick;
    ASSERT_NEAR(a.info().cost, b.info().cost, 1e-12 * b.info().cost) << tick;
    for (int k = 0; k < p->N; ++k) {
      ASSERT_LT((a.us()[static_cast<std::size_t>(k)] - b.us()[static_cast<std::size_t>(k)]).norm(), 1e-9) << tick << " " << k;
      ASSERT_LT((a.feedback(k) - b.feedback(k)).norm(), 1e-7 * b.feedback(k).norm()) << tick << " " << k;
    }
  }
}

TEST(IiwaSolver, PartialRelinearisationConvergesToTheSameOptimum) {
  // Inexact Newton: nodes outside the rollout's re-linearisation window keep an older A, B. The gradient
  // is then approximate while the trajectory moves, but every node is refreshed within N / k rollouts,
  // so at convergence the linearisation is exact again and the optimum is the same one.
  ReachOptions o;
  o.gravity_q_and_velocity = true;
  auto p = make_reach_problem(o);
  // With the exact velocity derivative (Crocoddyl's inexact one has no exactly stationary point, so two
  // algorithms would stop at slightly different places).
  for (int k = 0; k <= p->N; ++k) p->nodes[static_cast<std::size_t>(k)].ee_velocity_pinocchio_dq = false;
  SolverOptions exact, partial;
  exact.stop_threshold = partial.stop_threshold = 1e-11;
  exact.max_iterations = partial.max_iterations = 500;
  partial.rollout_relinearise_nodes = 3;
  FddpSolver a(robot()), b(robot());
  ASSERT_EQ(a.init(*p, exact), Status::Ok);
  ASSERT_EQ(b.init(*p, partial), Status::Ok);
  const Guess g = quasi_static(*p);
  EXPECT_EQ(a.solve(g.xs, g.us, false), Status::Converged);
  EXPECT_EQ(b.solve(g.xs, g.us, false), Status::Converged);
  EXPECT_NEAR(a.info().cost, b.info().cost, 1e-9 * a.info().cost);
  for (int k = 0; k < p->N; ++k)
    EXPECT_LT((a.us()[static_cast<std::size_t>(k)] - b.us()[static_cast<std::size_t>(k)]).norm(), 1e-4) << k;
  SolverOptions bad;
  bad.rollout_relinearise_nodes = -2;
  EXPECT_STREQ(validate_options(bad), "rollout_relinearise_nodes");
}

TEST(IiwaSolver, FractionalShiftKeepsTicksAllocationFree) {
  auto p = make_reach_problem({});
  SolverOptions opt;
  opt.rollout_relinearise_nodes = 2;
  FddpSolver s(robot());
  ASSERT_EQ(s.init(*p, opt), Status::Ok);
  s.solve(20);
  task::PickPlaceParams pp;
  pp.target_a = Vector3(0.45, 0.15, 1.0);
  pp.target_b = Vector3(0.40, -0.20, 0.9);
  const task::PickPlaceTask pick_place(pp);
  const auto n = testing_support::allocations_during([&] {
    for (int tick = 0; tick < 60; ++tick) {
      ASSERT_EQ(s.shift_warm_start(1.0 / 30.0, tick % 7 != 3), Status::Ok);
      ASSERT_EQ(control::set_task_costs(s, pick_place, 1e-3 * tick), Status::Ok);
      s.solve(1);
      ASSERT_TRUE(s.us()[0].allFinite());
    }
  });
  EXPECT_EQ(n, 0u);
}

TEST(IiwaSolver, AcceptFullStepTakesExactlyOneTrialPerIteration) {
  // Real-time iteration: one backward and one forward pass per iteration, and still the optimum.
  auto p = make_reach_problem({});
  SolverOptions opt;
  opt.accept_full_step = true;
  FddpSolver s(robot()), ref(robot());
  ASSERT_EQ(s.init(*p, opt), Status::Ok);
  ASSERT_EQ(ref.init(*p), Status::Ok);
  EXPECT_EQ(s.solve(), Status::Converged);
  EXPECT_EQ(ref.solve(), Status::Converged);
  EXPECT_EQ(s.info().forward_passes, s.info().backward_passes);
  EXPECT_EQ(s.info().steplength, 1.0);
  EXPECT_NEAR(s.info().cost, ref.info().cost, 1e-8 * ref.info().cost);
  // An MPC tick with a moved x0: still one trial.
  VectorX x0 = p->x0;
  x0(8) += 0.05;
  ASSERT_EQ(s.set_x0(x0), Status::Ok);
  s.shift_warm_start(0.1, true);
  s.solve(1);
  EXPECT_EQ(s.info().forward_passes, 1);
  EXPECT_LT((s.xs()[0] - x0).norm(), 1e-12);  // the full step closes the x0 gap
}

TEST(IiwaSolver, TheQuasiStaticGuessIsLinearisedOnce) {
  // Every node of the quasi-static guess is at (x0, g(q0)): the first derivative phase linearises the
  // dynamics once and copies it. A node that differs is linearised, and so is the node after it.
  auto p = make_reach_problem({});
  FddpSolver s(robot());
  ASSERT_EQ(s.init(*p), Status::Ok);
  Guess g = quasi_static(*p);
  s.solve(g.xs, g.us, false, 0);
  EXPECT_EQ(s.info().derivative_passes, 1);
  EXPECT_EQ(s.info().linearised_nodes, 1);
  g.us[10](3) += 1e-12;
  s.solve(g.xs, g.us, false, 0);
  EXPECT_EQ(s.info().linearised_nodes, 3);  // nodes 0, 10 and 11
}

TEST(IiwaSolver, AtMostOneDynamicsLinearisationPerNodeAndIteration) {
  // reach-n30 accepts every full step: each rollout linearises for the next iteration, except the last
  // one (its stopping test was known before the rollout), so 1 + 30 x (iterations) linearisations.
  // box-n30 rejects the full step in 25 of its 38 iterations; linearising every full-step rollout cost
  // 1651 there (and 211 on reach-n30): the rejected ones wasted, the accepted shorter steps linearised again.
  {
    auto p = make_reach_problem({});
    FddpSolver s(robot());
    ASSERT_EQ(s.init(*p), Status::Ok);
    const Guess g = quasi_static(*p);
    ASSERT_EQ(s.solve(g.xs, g.us, false), Status::Converged);
    EXPECT_EQ(s.info().linearised_nodes, 1 + p->N * s.info().iterations);
  }
  const ProblemFile file = read_problem_file(IIWA_BOX_REFERENCE_FILE);
  ASSERT_TRUE(file.ok()) << file.error;
  const ProblemSpec& box = file.problems[0];
  FddpSolver s(robot());
  ASSERT_EQ(s.init(*box.problem, box.options), Status::Ok);
  const Guess g = quasi_static(*box.problem);
  ASSERT_EQ(s.solve(g.xs, g.us, false), Status::Converged);
  EXPECT_EQ(s.info().iterations, 37);
  EXPECT_LE(s.info().linearised_nodes, 1 + box.problem->N * (s.info().iterations + 1));
}
