// FDDP benchmarks on the public reach problem (shared/reference/reach_public.json, built in by
// make_reach_problem): one full iteration, cold (derivatives + backward + line search from the
// quasi-static guess: a 1-iteration solve) and warm (the second iteration of a solve), a warm-started MPC
// tick (x0 moved along the closed loop, 1 iteration per call), and each phase (with its time per node).
// The iteration / MPC benchmarks also report the median, p99 and max of the individual calls (µs).
// ur5/fddp_iteration_n30: the cold iteration on the UR5's reach (6 joints, solver/reach.hpp).
//
// Cold solves with per-phase accounting (BM_cold_solve/<problem>): every problem of reach_public.json and
// box_public.json, and a pick-and-place problem with per-node weights at N = 60 (box_public.json's
// box-n100-dt02-pickplace cut to 60 nodes, with and without its torque limits), solved from the
// quasi-static guess as iiwa-ocp does. Counters per solve: solver_iterations (Crocoddyl's count), trials
// (line-search rollouts), linearised (dynamics linearisations, ABA derivatives), the median thread CPU time (cpu_us; the machine is shared, so
// CPU time is the steady figure) and per iteration / node-iteration, each phase's share of the solve's
// wall time (derivatives, backward incl. box-QPs, forward = rollouts) and the CPU time split by those
// shares, and, where the file gives Crocoddyl's median, crocoddyl_us and speedup = crocoddyl_us / cpu_us.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <deque>
#include <string>
#include <vector>

#include <cmath>
#include <cstdint>
#include <rt/cycle_stats.hpp>

#include "bench_threads.hpp"
#include <ur5/dynamics.hpp>

#include "solver/fddp.hpp"
#include "solver/generated_robot.hpp"
#include "solver/iiwa_robot.hpp"
#include "solver/node.hpp"
#include <control/task_costs.hpp>
#include <task/pick_place.hpp>
#include "solver/problem_json.hpp"
#include "solver/reach.hpp"

namespace {

using namespace solver;
using Clock = std::chrono::steady_clock;

// A robot's reach problem, its solver and the quasi-static guess (xs = x0, us = g(q0)).
template <int Nq>
struct SetupOf {
  std::unique_ptr<generic::OcpProblem<Nq>> problem;
  std::unique_ptr<generic::FddpSolver<Nq>> solver;
  std::vector<generic::VectorX<Nq>> xs0;
  std::vector<generic::VectorU<Nq>> us0;
};
using Setup = SetupOf<kNq>;

template <int Nq>
SetupOf<Nq> make_reach_setup(const generic::RobotModel<Nq>& robot, const generic::ReachTask<Nq>& task, int N) {
  SetupOf<Nq> s;
  ReachOptions o;
  o.N = N;
  s.problem = generic::make_reach_problem(task, o);
  s.solver = std::make_unique<generic::FddpSolver<Nq>>(robot);
  s.solver->init(*s.problem);
  generic::VectorU<Nq> g;
  robot.gravity(s.problem->x0.template head<Nq>(), g);
  s.xs0.assign(static_cast<std::size_t>(N + 1), s.problem->x0);
  s.us0.assign(static_cast<std::size_t>(N), g);
  return s;
}

// The iiwa's reach-n30 (make_reach_problem) at horizon N.
Setup make_setup(int N) { return make_reach_setup(iiwa14_robot(), iiwa14_reach_task(), N); }

// The UR5 (6 joints: generic::FddpSolver<6>) on its reach task.
SetupOf<6> make_ur5_setup(int N) {
  static const GeneratedRobot<ur5::Model> ur5_robot;
  return make_reach_setup<6>(ur5_robot, ur5_reach_task(), N);
}

// The tail counters of a timed benchmark (samples in us), with the project's one percentile
// definition (rt::summarize_exact, nearest rank), as bench_mpc.cpp and the loop reports use.
void report_tail(benchmark::State& state, const std::vector<double>& t) {
  if (t.empty()) return;
  std::vector<std::int64_t> ns(t.size());
  std::transform(t.begin(), t.end(), ns.begin(), [](double us) { return std::llround(us * 1e3); });
  const rt::LatencySummary s = rt::summarize_exact(std::move(ns));
  state.counters["p50_us"] = s.p50_us;
  state.counters["p99_us"] = s.p99_us;
  state.counters["max_us"] = s.max_us;
}

// One FDDP iteration from the quasi-static guess (what a 1-iteration cold solve costs).
template <int Nq>
void fddp_iteration_of(benchmark::State& state, SetupOf<Nq>& s) {
  std::vector<double> t;
  t.reserve(1 << 20);
  for (auto _ : state) {
    const auto t0 = Clock::now();
    benchmark::DoNotOptimize(s.solver->solve(s.xs0, s.us0, false, 1));
    const auto t1 = Clock::now();
    if (t.size() < t.capacity()) t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  report_tail(state, t);
}
void fddp_iteration(benchmark::State& state, int N) {
  Setup s = make_setup(N);
  fddp_iteration_of(state, s);
}

// A steady-state iteration: the second iteration of a cold solve (its dynamics derivatives come from the
// first iteration's accepted rollout). Each repetition redoes the first iteration untimed.
void fddp_iteration_warm(benchmark::State& state, int N) {
  Setup s = make_setup(N);
  std::vector<double> t;
  t.reserve(1 << 20);
  for (auto _ : state) {
    s.solver->solve(s.xs0, s.us0, false, 1);
    const auto t0 = Clock::now();
    benchmark::DoNotOptimize(s.solver->solve(1));
    const auto t1 = Clock::now();
    const double us = std::chrono::duration<double, std::micro>(t1 - t0).count();
    state.SetIterationTime(us * 1e-6);
    if (t.size() < t.capacity()) t.push_back(us);
  }
  report_tail(state, t);
}

// MPC on the public reach problem: each call applies the plan's first control to the model (the plant),
// moves x0 there, shifts the warm start and runs one FDDP iteration. The closed loop reaches the target
// in about 30 ticks and would then rest at the optimum, where line searches run at the rounding-noise
// floor; so every 25 ticks (untimed) it restarts from x0 with the converged cold solution.
void mpc_tick(benchmark::State& state, int N) {
  Setup s = make_setup(N);
  s.solver->solve(s.xs0, s.us0, false);
  const std::vector<VectorX> xs_conv(s.solver->xs().begin(), s.solver->xs().end());
  const std::vector<VectorU> us_conv(s.solver->us().begin(), s.solver->us().end());
  const RobotModel& robot = iiwa14_robot();
  const double dt = s.problem->dt;
  std::vector<double> t;
  t.reserve(1 << 20);
  long ticks = 0, extra = 0;
  int since_restart = 0;
  for (auto _ : state) {
    if (++since_restart == 25) {
      state.PauseTiming();
      since_restart = 0;
      s.solver->set_x0(s.problem->x0);
      s.solver->solve(xs_conv, us_conv, true, 0);
      state.ResumeTiming();
    }
    const auto t0 = Clock::now();
    VectorX x1;
    running_calc(robot, s.solver->problem().node(0), dt, s.solver->problem().x0, s.solver->us()[0], x1);
    s.solver->set_x0(x1);
    s.solver->shift_warm_start();
    benchmark::DoNotOptimize(s.solver->solve(1));
    const auto t1 = Clock::now();
    ++ticks;
    extra += s.solver->info().forward_passes - 1;
    if (t.size() < t.capacity()) t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  report_tail(state, t);
  state.counters["extra_rollouts_per_tick"] = static_cast<double>(extra) / static_cast<double>(ticks);
}

// The same closed loop as one real-time iteration per tick (fddp.hpp; what MpcController runs): the
// feedback phase u0 = first_control(x^) (mpc_feedback_*: measurement in -> control out), then the
// preparation: x0 <- x^, the step (apply_direction), the warm-start shift, derivatives and backward pass
// for the next tick (prepare_direction). With the solver's default line search and the restarts of
// BM_mpc_tick_* (untimed). mpc_tick_*: the benchmark time is the plant's step (one running_calc, as in
// BM_mpc_tick_*) + feedback + preparation; the counters p50/p99/max_us are feedback + preparation alone
// and feedback_p50_us the feedback. mpc_feedback_*: only the feedback phase is timed (Google
// Benchmark's pause/resume around the rest adds its own overhead to the benchmark time, so p50_us,
// p99_us and max_us, read directly around the call, are the figures). Benchmark names without
// suffixes (no manual time, no fixed iteration count), as tools/bench_summary.py looks them up; so
// mpc_feedback_* runs Google Benchmark's automatic count (~1e5 feedbacks, each with its untimed
// preparation: ~15 s at N = 30 and ~1 min at N = 100 on a loaded machine).
struct RtiLoop {
  Setup s;
  std::vector<VectorX> xs_conv;
  std::vector<VectorU> us_conv;
  VectorU u0;
  VectorX x;  // the next measurement
  int since_restart = 0;
  explicit RtiLoop(int N) : s(make_setup(N)) {
    s.solver->solve(s.xs0, s.us0, false);
    xs_conv.assign(s.solver->xs().begin(), s.solver->xs().end());
    us_conv.assign(s.solver->us().begin(), s.solver->us().end());
    restart();
    x = measure();
  }
  void restart() {
    s.solver->set_x0(s.problem->x0);
    s.solver->solve(xs_conv, us_conv, true, 0);
    s.solver->prepare_direction();
    u0 = s.solver->us()[0];
  }
  // The plant: the state after one node under the last command (untimed).
  VectorX measure() const {
    VectorX x1;
    running_calc(iiwa14_robot(), s.solver->problem().node(0), s.problem->dt, s.solver->problem().x0, u0, x1);
    return x1;
  }
  void feedback(const VectorX& x) { s.solver->first_control(x, u0); }
  // Returns the step's line-search trials.
  int prepare(const VectorX& x) {
    s.solver->set_x0(x);
    s.solver->apply_direction();
    const int trials = s.solver->info().forward_passes;
    s.solver->shift_warm_start();
    s.solver->prepare_direction();
    return trials;
  }
};

// threads = 2: the derivative phase's nodes split with a node worker (bench_threads.hpp) on another CPU;
// wake_p50_us / wake_p99_us: the worker's wake-up (release to the start of its job).
void mpc_tick_rti(benchmark::State& state, int N, int threads = 1) {
  RtiLoop loop(N);
  bench::BenchWorker bw;
  if (threads == 2) {
    std::string why;
    if (!bw.start(why) || !loop.s.solver->set_node_worker(&bw.worker)) {
      state.SkipWithError(("no node worker: " + why).c_str());
      return;
    }
  }
  std::vector<double> t, fb;
  t.reserve(1 << 20);
  fb.reserve(1 << 20);
  long ticks = 0, extra = 0;
  for (auto _ : state) {
    if (++loop.since_restart == 25) {
      state.PauseTiming();
      loop.since_restart = 0;
      loop.restart();
      state.ResumeTiming();
    }
    const VectorX x = loop.measure();
    const auto t0 = Clock::now();
    loop.feedback(x);
    const auto t1 = Clock::now();
    const int trials = loop.prepare(x);
    const auto t2 = Clock::now();
    ++ticks;
    extra += trials - 1;
    if (t.size() < t.capacity()) {
      t.push_back(std::chrono::duration<double, std::micro>(t2 - t0).count());
      fb.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    if (threads == 2) {
      bw.collect();
      if (bw.busy()) {
        state.PauseTiming();
        bw.wait_idle();
        state.ResumeTiming();
      }
    }
  }
  loop.s.solver->set_node_worker(nullptr);
  report_tail(state, t);
  std::sort(fb.begin(), fb.end());
  if (!fb.empty()) state.counters["feedback_p50_us"] = fb[fb.size() / 2];
  state.counters["extra_rollouts_per_tick"] = static_cast<double>(extra) / static_cast<double>(ticks);
  if (threads == 2) {
    const rt::LatencySummary w = rt::summarize_exact(bw.wake_ns);
    state.counters["wake_p50_us"] = w.p50_us;
    state.counters["wake_p99_us"] = w.p99_us;
    state.counters["wake_max_us"] = w.max_us;
    state.counters["worker_misses"] = static_cast<double>(bw.worker.misses());
    state.counters["busy_waits"] = static_cast<double>(bw.busy_waits);
    state.counters["worker_cpu"] = bw.cpu;
  }
}

void mpc_feedback_rti(benchmark::State& state, int N) {
  RtiLoop loop(N);
  std::vector<double> t;
  t.reserve(1 << 20);
  for (auto _ : state) {
    const auto t0 = Clock::now();
    loop.feedback(loop.x);
    benchmark::DoNotOptimize(loop.u0.data());
    const auto t1 = Clock::now();
    state.PauseTiming();
    if (t.size() < t.capacity()) t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    loop.prepare(loop.x);
    if (++loop.since_restart == 25) {
      loop.since_restart = 0;
      loop.restart();
    }
    loop.x = loop.measure();
    state.ResumeTiming();
  }
  report_tail(state, t);
}

// MPC with the paper's pick-and-place weights (targets 0.3 m apart, Tc = 2 s, per-node weights and
// targets updated every tick), so the robot keeps moving without restarts.
void mpc_tick_pick_place(benchmark::State& state, int N) {
  Setup s = make_setup(N);
  task::PickPlaceParams pp;
  pp.target_a = Vector3(0.45, 0.15, 1.0);
  pp.target_b = Vector3(0.45, -0.15, 1.0);
  pp.weight_scale = 10.0;
  const task::PickPlaceTask pick_place(pp);
  control::set_task_costs(*s.solver, pick_place, 0.0);
  s.solver->solve(s.xs0, s.us0, false);
  const RobotModel& robot = iiwa14_robot();
  const double dt = s.problem->dt;
  std::vector<double> t;
  t.reserve(1 << 20);
  long ticks = 0, extra = 0;
  for (auto _ : state) {
    const auto t0 = Clock::now();
    VectorX x1;
    running_calc(robot, s.solver->problem().node(0), dt, s.solver->problem().x0, s.solver->us()[0], x1);
    s.solver->set_x0(x1);
    s.solver->shift_warm_start();
    ++ticks;
    control::set_task_costs(*s.solver, pick_place, static_cast<double>(ticks) * dt);
    benchmark::DoNotOptimize(s.solver->solve(1));
    const auto t1 = Clock::now();
    extra += s.solver->info().forward_passes - 1;
    if (t.size() < t.capacity()) t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  report_tail(state, t);
  state.counters["extra_rollouts_per_tick"] = static_cast<double>(extra) / static_cast<double>(ticks);
}

// Phases at the state of a converged solve.
// calc: values of every node (ABA + costs). derivatives: full linearisation (ABA derivatives + cost
// derivatives); derivatives_costs: the cost part only (what remains when the dynamics derivatives come
// from the accepted rollout). backward: Riccati pass. forward: the alpha = 1 rollout with ABA
// derivatives (default); forward_values: a rollout with plain ABA (alpha < 1 trials, or the option off).
enum class Phase { Calc, Derivatives, DerivativesCosts, Backward, Forward, ForwardValues };
// From the quasi-static guess, `iterations` iterations (-1: the whole solve) before the phase is timed.
void phase_loop(benchmark::State& state, Setup& s, int N, Phase ph, int iterations);
void phase(benchmark::State& state, int N, Phase ph) {
  Setup s = make_setup(N);
  phase_loop(state, s, N, ph, 2);
}
void phase_loop(benchmark::State& state, Setup& s, int N, Phase ph, int iterations) {
  s.solver->solve(s.xs0, s.us0, false, iterations);
  s.solver->compute_derivatives();
  s.solver->backward_pass();
  if (ph == Phase::ForwardValues) {
    SolverOptions o = s.solver->options();
    o.reuse_rollout_derivatives = false;
    s.solver->set_options(o);
  }
  for (auto _ : state) {
    switch (ph) {
      case Phase::Calc:
        benchmark::DoNotOptimize(s.solver->calc());
        break;
      case Phase::Derivatives:
        s.solver->invalidate_linearisation();
        benchmark::DoNotOptimize(s.solver->compute_derivatives());
        break;
      case Phase::DerivativesCosts:
        benchmark::DoNotOptimize(s.solver->compute_derivatives());
        break;
      case Phase::Backward:
        benchmark::DoNotOptimize(s.solver->backward_pass());
        break;
      case Phase::Forward:
      case Phase::ForwardValues:
        benchmark::DoNotOptimize(s.solver->forward_pass(1.0));
        break;
    }
  }
  // Time per node (the display is seconds per node: 1.2u = 1.2 µs).
  state.counters["per_node"] = benchmark::Counter(static_cast<double>(N), benchmark::Counter::kIsIterationInvariantRate |
                                                                             benchmark::Counter::kInvert);
}

// ---- Cold solves with per-phase accounting --------------------------------------------------------------

struct ColdProblem {
  std::string name;
  std::unique_ptr<OcpProblem> problem;
  SolverOptions options;
  double crocoddyl_us = 0.0;  // expected.solve_us_median, 0 when unknown
};

std::deque<ColdProblem>& cold_problems() {
  static std::deque<ColdProblem> problems;  // stable addresses for the registered benchmarks
  return problems;
}

Setup make_setup(const ColdProblem& cp) {
  Setup s;
  s.problem = std::make_unique<OcpProblem>(*cp.problem);
  s.solver = std::make_unique<FddpSolver>(iiwa14_robot());
  SolverOptions o = cp.options;
  o.measure_phases = true;
  s.solver->init(*s.problem, o);
  VectorU g;
  iiwa14_robot().gravity(s.problem->x0.head<kNq>(), g);
  s.xs0.assign(static_cast<std::size_t>(s.problem->N + 1), s.problem->x0);
  s.us0.assign(static_cast<std::size_t>(s.problem->N), g);
  return s;
}

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

void cold_solve(benchmark::State& state, const ColdProblem* cp) {
  Setup s = make_setup(*cp);
  const SolverOptions options = s.solver->options();
  double derivatives = 0.0, backward = 0.0, forward = 0.0;
  std::vector<double> cpu;
  cpu.reserve(1 << 16);
  SolveInfo info;
  for (auto _ : state) {
    state.PauseTiming();
    s.solver->init(*s.problem, options);
    state.ResumeTiming();
    const double c0 = thread_cpu_us();
    benchmark::DoNotOptimize(s.solver->solve(s.xs0, s.us0, false));
    if (cpu.size() < cpu.capacity()) cpu.push_back(thread_cpu_us() - c0);
    info = s.solver->info();
    derivatives += info.derivatives_us;
    backward += info.backward_us;
    forward += info.forward_us;
  }
  if (cpu.empty()) return;
  std::sort(cpu.begin(), cpu.end());
  const double cpu_us = cpu[cpu.size() / 2];
  const double phases = derivatives + backward + forward;
  state.counters["solver_iterations"] = info.iterations;  // Crocoddyl's count; every repetition is the same solve
  state.counters["trials"] = info.forward_passes;
  state.counters["linearised"] = info.linearised_nodes;
  state.counters["cpu_us"] = cpu_us;  // median thread CPU time of one solve
  state.counters["per_iteration_us"] = cpu_us / info.backward_passes;
  state.counters["per_node_iteration_ns"] = 1e3 * cpu_us / (info.backward_passes * s.problem->N);
  // Shares of the solve's wall time per phase (the rest is bookkeeping), and the CPU time split by them.
  state.counters["derivatives_pct"] = 100.0 * derivatives / phases;
  state.counters["backward_pct"] = 100.0 * backward / phases;
  state.counters["forward_pct"] = 100.0 * forward / phases;
  state.counters["derivatives_us"] = cpu_us * derivatives / phases;
  state.counters["backward_us"] = cpu_us * backward / phases;
  state.counters["forward_us"] = cpu_us * forward / phases;
  if (cp->crocoddyl_us > 0.0) {
    state.counters["crocoddyl_us"] = cp->crocoddyl_us;
    state.counters["speedup"] = cp->crocoddyl_us / cpu_us;  // Crocoddyl's wall-time median / our CPU median
  }
}

// A pick-and-place problem with per-node weights at N = 60: the first 60 nodes of box-n100-dt02-pickplace
// (their per-node weights unchanged; node 60 becomes the terminal node with its own weights).
void add_pick_place_n60(const ColdProblem& n100) {
  for (bool limits : {true, false}) {
    ColdProblem cp;
    cp.name = limits ? "pickplace-n60-box" : "pickplace-n60-free";
    cp.problem = std::make_unique<OcpProblem>(*n100.problem);
    cp.options = n100.options;
    OcpProblem& p = *cp.problem;
    const int N = 60;
    NodeCosts term = p.node(p.N);
    const NodeCosts& at60 = p.node(N);
    term.ee_position_weight = at60.ee_position_weight;
    term.ee_position_target = at60.ee_position_target;
    term.ee_velocity_weight = at60.ee_velocity_weight;
    p.N = N;
    p.nodes[static_cast<std::size_t>(N)] = term;
    p.has_torque_limits = limits;
    cold_problems().push_back(std::move(cp));
  }
}

bool register_cold_solves() {
  for (const char* path : {IIWA_REACH_REFERENCE, IIWA_BOX_REFERENCE}) {
    ProblemFile f = read_problem_file(path);
    if (!f.ok()) {
      std::fprintf(stderr, "bench_solver: %s: %s (its cold solves are not registered)\n", path, f.error.c_str());
      continue;
    }
    for (ProblemSpec& spec : f.problems) {
      ColdProblem cp{spec.name, std::move(spec.problem), spec.options, spec.reference_solve_us};
      cold_problems().push_back(std::move(cp));
      if (cold_problems().back().name == "box-n100-dt02-pickplace") add_pick_place_n60(cold_problems().back());
    }
  }
  for (const ColdProblem& cp : cold_problems())
    benchmark::RegisterBenchmark(("BM_cold_solve/" + cp.name).c_str(), cold_solve, &cp)->Unit(benchmark::kMicrosecond);
  return true;
}
const bool kColdSolvesRegistered = register_cold_solves();

// The per-node weight update of the pick-and-place task (what an MPC tick does before its iteration):
// N + 1 nodes, the task's objective + two validated setters each.
void BM_apply_pick_place_n60(benchmark::State& state) {
  ReachOptions o;
  o.N = 60;
  auto p = make_reach_problem(o);
  FddpSolver solver(iiwa14_robot());
  solver.init(*p);
  task::PickPlaceParams pp;
  pp.target_a = Vector3(0.45, 0.15, 1.0);
  pp.target_b = Vector3(0.45, -0.15, 1.0);
  const task::PickPlaceTask pick_place(pp);
  double t = 0.0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(control::set_task_costs(solver, pick_place, t));
    t += 0.001;
  }
  state.counters["per_node"] = benchmark::Counter(61.0, benchmark::Counter::kIsIterationInvariantRate |
                                                           benchmark::Counter::kInvert);
}

// The backward pass of box-FDDP (a box-QP per node) at the optimum of box-n30 (43 controls at a bound).
void BM_fddp_phase_backward_box_n30(benchmark::State& state) {
  for (const ColdProblem& cp : cold_problems()) {
    if (cp.name != "box-n30-dt03-gravq0") continue;
    Setup s = make_setup(cp);
    phase_loop(state, s, cp.problem->N, Phase::Backward, -1);  // converged: feasible, so the box-QP runs
    return;
  }
  state.SkipWithError("box_public.json not read");
}

void BM_fddp_iteration_n30(benchmark::State& st) { fddp_iteration(st, 30); }
void BM_fddp_iteration_n100(benchmark::State& st) { fddp_iteration(st, 100); }
void BM_ur5_fddp_iteration_n30(benchmark::State& st) {
  SetupOf<6> s = make_ur5_setup(30);
  fddp_iteration_of(st, s);
}
void BM_fddp_iteration_warm_n30(benchmark::State& st) { fddp_iteration_warm(st, 30); }
void BM_fddp_iteration_warm_n100(benchmark::State& st) { fddp_iteration_warm(st, 100); }
void BM_mpc_tick_n30(benchmark::State& st) { mpc_tick(st, 30); }
void BM_mpc_tick_n100(benchmark::State& st) { mpc_tick(st, 100); }
void BM_mpc_tick_pick_place_n30(benchmark::State& st) { mpc_tick_pick_place(st, 30); }
void BM_fddp_phase_calc_n30(benchmark::State& st) { phase(st, 30, Phase::Calc); }
void BM_fddp_phase_derivatives_costs_n30(benchmark::State& st) { phase(st, 30, Phase::DerivativesCosts); }
void BM_fddp_phase_forward_values_n30(benchmark::State& st) { phase(st, 30, Phase::ForwardValues); }
void BM_fddp_phase_derivatives_n30(benchmark::State& st) { phase(st, 30, Phase::Derivatives); }
void BM_fddp_phase_backward_n30(benchmark::State& st) { phase(st, 30, Phase::Backward); }
void BM_fddp_phase_forward_n30(benchmark::State& st) { phase(st, 30, Phase::Forward); }
void BM_fddp_phase_calc_n100(benchmark::State& st) { phase(st, 100, Phase::Calc); }
void BM_fddp_phase_derivatives_n100(benchmark::State& st) { phase(st, 100, Phase::Derivatives); }
void BM_fddp_phase_backward_n100(benchmark::State& st) { phase(st, 100, Phase::Backward); }
void BM_fddp_phase_forward_n100(benchmark::State& st) { phase(st, 100, Phase::Forward); }

// Full cold solve of reach-n30 (6 iterations), comparable with the reference's solve_us_median.
void BM_fddp_cold_solve_reach_n30(benchmark::State& state) {
  Setup s = make_setup(30);
  for (auto _ : state) benchmark::DoNotOptimize(s.solver->solve(s.xs0, s.us0, false));
}

// The same with the derivative phases split with a node worker (bench_threads.hpp): where the rollout did
// not linearise the dynamics (rejected full steps), the phase linearises every node's dynamics too.
void BM_fddp_cold_solve_reach_n30_threads2(benchmark::State& state) {
  Setup s = make_setup(30);
  bench::BenchWorker bw;
  std::string why;
  if (!bw.start(why) || !s.solver->set_node_worker(&bw.worker)) {
    state.SkipWithError(("no node worker: " + why).c_str());
    return;
  }
  for (auto _ : state) {
    benchmark::DoNotOptimize(s.solver->solve(s.xs0, s.us0, false));
    if (bw.busy()) {
      state.PauseTiming();
      bw.wait_idle();
      state.ResumeTiming();
    }
  }
  s.solver->set_node_worker(nullptr);
  state.counters["worker_misses"] = static_cast<double>(bw.worker.misses());
}

}  // namespace

BENCHMARK(BM_fddp_iteration_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_iteration_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ur5_fddp_iteration_n30)->Name("ur5/fddp_iteration_n30")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_iteration_warm_n30)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_iteration_warm_n100)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_mpc_tick_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_mpc_tick_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_mpc_tick_pick_place_n30)->Unit(benchmark::kMicrosecond);
// The names bench/anchors.json's crocoddyl_us.mpc_tick_* and tools/bench_summary.py read.
BENCHMARK_CAPTURE(mpc_tick_rti, n30, 30)->Name("mpc_tick_n30")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_tick_rti, n100, 100)->Name("mpc_tick_n100")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_tick_rti, n30_threads2, 30, 2)->Name("mpc_tick_n30_threads2")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_tick_rti, n100_threads2, 100, 2)->Name("mpc_tick_n100_threads2")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_feedback_rti, n30, 30)->Name("mpc_feedback_n30")->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_feedback_rti, n100, 100)->Name("mpc_feedback_n100")->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_calc_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_derivatives_costs_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_forward_values_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_derivatives_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_backward_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_forward_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_calc_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_derivatives_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_backward_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_forward_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_cold_solve_reach_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_cold_solve_reach_n30_threads2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_backward_box_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_apply_pick_place_n60)->Unit(benchmark::kMicrosecond);
