// Two threads for the MPC's derivative phase (solver/node_worker.hpp, solver/src/node_pass.hpp): every
// output of a tick is bit for bit that of one thread, over many warm-started ticks on the moving arm (the
// start-up solve runs on one thread); no
// allocation per tick; a worker that misses its barrier (held by its test hook) cuts the tick at the
// budget, is counted, is never waited for without bound, and the controller resumes once it is free.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <sim/robot_sim.hpp>
#include <solver/iiwa_robot.hpp>
#include <solver/node_worker.hpp>
#include <solver/reach.hpp>
#include <thread>
#include <type_traits>

#include "../support/alloc_counter.hpp"
#include "control/mpc.hpp"
#include "control/task_config.hpp"

namespace {

using control::MpcController;
using Clock = std::chrono::steady_clock;

control::TaskConfig task_config(int N) {
  return control::load_task_config(IIWA_DEFAULT_TASK, {"ocp.horizon=" + std::to_string(N)});
}

template <class A, class B>
bool same_bits(const A& a_expr, const B& b_expr) {
  const auto a = a_expr.eval();
  const auto b = b_expr.eval();
  static_assert(std::is_same_v<typename decltype(a)::Scalar, double>);
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), sizeof(double) * static_cast<std::size_t>(a.size())) == 0;
}

bool same_double(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every output of the solver and of the tick, bitwise.
void expect_same(const MpcController& a, const MpcController& b, int tick) {
  const solver::FddpSolver& s = a.solver();
  const solver::FddpSolver& t = b.solver();
  const int N = s.horizon();
  ASSERT_TRUE(same_bits(a.last_tick().tau, b.last_tick().tau)) << "tick " << tick;
  ASSERT_TRUE(same_bits(a.last_tick().u0, b.last_tick().u0)) << "tick " << tick;
  ASSERT_TRUE(same_double(s.info().cost, t.info().cost)) << "tick " << tick;
  ASSERT_TRUE(same_double(a.last_tick().cost, b.last_tick().cost)) << "tick " << tick;
  ASSERT_EQ(s.info().linearised_nodes, t.info().linearised_nodes) << "tick " << tick;
  ASSERT_EQ(s.direction_ready(), t.direction_ready()) << "tick " << tick;
  for (int k = 0; k <= N; ++k) {
    ASSERT_TRUE(same_bits(s.xs()[static_cast<std::size_t>(k)], t.xs()[static_cast<std::size_t>(k)])) << "x " << k;
    ASSERT_TRUE(same_bits(s.gap(k), t.gap(k))) << "gap " << k << " tick " << tick;
  }
  for (int k = 0; k < N; ++k) {
    ASSERT_TRUE(same_bits(s.us()[static_cast<std::size_t>(k)], t.us()[static_cast<std::size_t>(k)])) << "u " << k;
    ASSERT_TRUE(same_bits(s.feedforward(k), t.feedforward(k))) << "k " << k << " tick " << tick;
    const solver::MatrixUX Ka = s.feedback(k), Kb = t.feedback(k);
    ASSERT_TRUE(same_bits(Ka.reshaped(), Kb.reshaped())) << "K " << k << " tick " << tick;
  }
}

// A worker as the tests run it: SCHED_OTHER on a shared, loaded machine, where a spinning thread is
// descheduled for milliseconds: without a deadline the tests wait for it up to 10 s, except where a
// stall is meant to be cut at the default 1 ms.
struct Worker {
  solver::NodeWorker w;
  Worker() {
    std::string e;
    EXPECT_TRUE(w.start({}, e)) << e;
    w.set_stall_limit_ns(10'000'000'000);
  }
};

// Holds the worker at the start of its next job while `hold` is set (a stalled worker).
struct Stall {
  std::atomic<bool> hold{false};
  std::atomic<int> held{0};
};
void stall_hook(void* user) noexcept {
  auto* s = static_cast<Stall*>(user);
  if (!s->hold.load()) return;
  s->held.fetch_add(1);
  while (s->hold.load()) std::this_thread::yield();
}

void one_vs_two_threads(int N, int ticks) {
  const control::TaskConfig task = task_config(N);
  MpcController one(task.mpc, solver::iiwa14_robot(), task.task);
  MpcController two(task.mpc, solver::iiwa14_robot(), task.task);
  Worker worker;
  ASSERT_TRUE(two.set_node_worker(&worker.w));
  ASSERT_TRUE(one.init(task.initial));
  ASSERT_TRUE(two.init(task.initial));  // the start-up solve: on this thread alone (the worker idle)
  expect_same(one, two, -1);
  sim::SimConfig sc;
  sc.control_dt = task.control_period_s;
  sim::RobotSim robot(sc);
  robot.reset(task.initial.q, task.initial.v);
  const std::uint64_t jobs_before = worker.w.jobs();
  for (int i = 0; i < ticks; ++i) {
    const sim::Measurement& m = robot.measurement();
    const double t = i * task.control_period_s;
    control::VectorQ ta, tb;
    ASSERT_EQ(one.tick(t, {m.q, m.v}, ta), control::TickStatus::Ok);
    ASSERT_EQ(two.tick(t, {m.q, m.v}, tb), control::TickStatus::Ok);
    expect_same(one, two, i);
    if (testing::Test::HasFatalFailure()) return;
    robot.step(ta);
  }
  EXPECT_GE(worker.w.jobs() - jobs_before, static_cast<std::uint64_t>(ticks));  // the worker took part
  EXPECT_EQ(worker.w.misses(), 0u);
  EXPECT_EQ(two.stats().worker_misses, 0u);
  EXPECT_EQ(two.stats().budget_cuts, one.stats().budget_cuts);
  two.set_node_worker(nullptr);
}

TEST(MpcThreads, TwoThreadsGiveEveryOutputBitForBitN30) { one_vs_two_threads(30, 1500); }
TEST(MpcThreads, TwoThreadsGiveEveryOutputBitForBitN100) { one_vs_two_threads(100, 300); }

TEST(MpcThreads, TwoThreadTicksAllocateNothing) {
  const control::TaskConfig task = task_config(30);
  MpcController c(task.mpc, solver::iiwa14_robot(), task.task);
  Worker worker;
  ASSERT_TRUE(c.set_node_worker(&worker.w));
  ASSERT_TRUE(c.init(task.initial));
  control::VectorQ tau;
  for (int i = 0; i < 20; ++i) c.tick(i * 1e-3, task.initial, tau);
  const std::uint64_t jobs = worker.w.jobs();
  const auto n = testing_support::allocations_during([&] {
    for (int i = 20; i < 220; ++i) c.tick(i * 1e-3, task.initial, tau);
  });
  EXPECT_EQ(n, 0u);
  EXPECT_GE(worker.w.jobs() - jobs, 200u);
  c.set_node_worker(nullptr);
}

// The worker held past the budget: the tick's preparation is cut (counted as a budget cut and a worker
// miss) and returns although the worker is still held; while it is held every preparation is refused and
// the feedback keeps commanding the last policy; once released, the ticks are normal again.
TEST(MpcThreads, AStalledWorkerCutsTheTickAtTheBudgetAndIsCounted) {
  control::TaskConfig task = task_config(30);
  task.mpc.iteration_cutoff_s = 50e-3;  // the unstalled ticks end long before it, even on a loaded machine
  MpcController c(task.mpc, solver::iiwa14_robot(), task.task);
  Worker worker;
  Stall stall;
  worker.w.set_stall_hook(stall_hook, &stall);
  ASSERT_TRUE(c.set_node_worker(&worker.w));
  ASSERT_TRUE(c.init(task.initial));
  control::VectorQ tau;
  for (int i = 0; i < 10; ++i) ASSERT_EQ(c.tick(i * 1e-3, task.initial, tau), control::TickStatus::Ok);
  ASSERT_EQ(c.stats().budget_cuts, 0u);
  stall.hold = true;
  ASSERT_EQ(c.tick(0.010, task.initial, tau), control::TickStatus::Ok);  // returns: the worker is not waited for
  EXPECT_TRUE(c.last_tick().budget_cut);
  EXPECT_EQ(c.stats().worker_misses, 1u);
  EXPECT_EQ(c.stats().budget_cuts, 1u);
  EXPECT_FALSE(c.solver().node_worker_idle());
  for (int i = 11; i < 15; ++i) {  // still held: refused, cut, the last policy commands
    ASSERT_EQ(c.tick(i * 1e-3, task.initial, tau), control::TickStatus::Ok);
    EXPECT_TRUE(c.last_tick().budget_cut);
    EXPECT_TRUE(tau.allFinite());
  }
  EXPECT_EQ(c.stats().budget_cuts, 5u);
  EXPECT_EQ(stall.held.load(), 1);  // never released again while busy
  stall.hold = false;
  while (!c.solver().node_worker_idle()) std::this_thread::yield();
  for (int i = 15; i < 40; ++i) ASSERT_EQ(c.tick(i * 1e-3, task.initial, tau), control::TickStatus::Ok);
  EXPECT_FALSE(c.last_tick().budget_cut);
  EXPECT_EQ(c.stats().budget_cuts, 5u);
  EXPECT_EQ(c.stats().worker_misses, 1u);
  EXPECT_EQ(c.stats().prepare_failures, 0u);
  c.set_node_worker(nullptr);
}

// Without a budget the wait is bounded too (node_pass.hpp: 1 ms after the release): a cold solve with a
// held worker returns Timeout, later calls are refused while it is held, and the solver works after; a
// cold solve of the reach problem with two threads is bit for bit the one-thread solve.
TEST(MpcThreads, AStalledWorkerWithoutABudgetIsWaitedForAMillisecondAtMost) {
  solver::ReachOptions ro;
  ro.N = 30;
  const auto problem = solver::make_reach_problem(ro);
  solver::FddpSolver one(solver::iiwa14_robot()), s(solver::iiwa14_robot());
  ASSERT_EQ(one.init(*problem), solver::Status::Ok);
  ASSERT_EQ(s.init(*problem), solver::Status::Ok);
  Worker worker;
  Stall stall;
  worker.w.set_stall_hook(stall_hook, &stall);
  ASSERT_TRUE(s.set_node_worker(&worker.w));
  worker.w.set_stall_limit_ns(solver::NodeWorker::kDefaultStallLimitNs);
  stall.hold = true;
  EXPECT_EQ(s.solve(3), solver::Status::Timeout);
  EXPECT_TRUE(s.info().worker_missed);
  EXPECT_TRUE(s.info().budget_cut);
  EXPECT_EQ(worker.w.misses(), 1u);
  EXPECT_EQ(s.prepare_direction(), solver::Status::Timeout);
  EXPECT_EQ(s.set_ee_velocity_weight(0, 1.0), solver::Status::Timeout);
  EXPECT_FALSE(s.set_node_worker(nullptr));  // not while the worker still runs a job
  stall.hold = false;
  while (!s.node_worker_idle()) std::this_thread::yield();
  worker.w.set_stall_limit_ns(10'000'000'000);
  ASSERT_EQ(s.init(*problem), solver::Status::Ok);  // the one-thread solver's state, the worker kept
  EXPECT_EQ(one.solve(), s.solve());
  EXPECT_FALSE(s.info().worker_missed);
  EXPECT_EQ(one.info().iterations, s.info().iterations);
  EXPECT_TRUE(same_double(one.info().cost, s.info().cost));
  for (int k = 0; k < ro.N; ++k) {
    EXPECT_TRUE(same_bits(one.us()[static_cast<std::size_t>(k)], s.us()[static_cast<std::size_t>(k)])) << k;
    EXPECT_TRUE(same_bits(one.feedback(k).reshaped(), s.feedback(k).reshaped())) << k;
  }
  EXPECT_TRUE(s.set_node_worker(nullptr));
}

// The start-up solve runs on the calling thread alone: with the worker held (a worker not yet scheduled on
// a loaded machine) init succeeds and releases it no job; the first tick uses it (held: cut, counted).
TEST(MpcThreads, TheStartUpSolveNeedsNoWorker) {
  control::TaskConfig task = task_config(30);
  task.mpc.iteration_cutoff_s = 50e-3;
  MpcController c(task.mpc, solver::iiwa14_robot(), task.task);
  Worker worker;
  Stall stall;
  worker.w.set_stall_hook(stall_hook, &stall);
  worker.w.set_stall_limit_ns(solver::NodeWorker::kDefaultStallLimitNs);
  ASSERT_TRUE(c.set_node_worker(&worker.w));
  stall.hold = true;
  ASSERT_TRUE(c.init(task.initial));
  EXPECT_EQ(worker.w.jobs(), 0u);
  EXPECT_EQ(stall.held.load(), 0);
  control::VectorQ tau;
  ASSERT_EQ(c.tick(0.0, task.initial, tau), control::TickStatus::Ok);
  EXPECT_TRUE(c.last_tick().budget_cut);
  EXPECT_EQ(c.stats().worker_misses, 1u);
  EXPECT_TRUE(tau.allFinite());
  stall.hold = false;
  while (!c.solver().node_worker_idle()) std::this_thread::yield();
  EXPECT_TRUE(c.set_node_worker(nullptr));
}

TEST(MpcThreads, AWorkerThatIsNotRunningIsRefused) {
  const control::TaskConfig task = task_config(30);
  MpcController c(task.mpc, solver::iiwa14_robot(), task.task);
  solver::NodeWorker idle;
  EXPECT_FALSE(c.set_node_worker(&idle));
}

}  // namespace
