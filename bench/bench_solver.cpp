// FDDP benchmarks on the public reach problem (shared/reference/reach_public.json, built in by
// make_reach_problem): one full iteration, cold (derivatives + backward + line search from the
// quasi-static guess: a 1-iteration solve) and warm (the second iteration of a solve), a warm-started MPC
// tick (x0 moved along the closed loop, 1 iteration per call), and each phase.
// The iteration / MPC benchmarks also report the median, p99 and max of the individual calls (µs).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "iiwa_solver/fddp.hpp"
#include "iiwa_solver/iiwa_robot.hpp"
#include "iiwa_solver/node.hpp"
#include "iiwa_solver/pick_place.hpp"
#include "iiwa_solver/reach.hpp"

namespace {

using namespace iiwa_solver;
using Clock = std::chrono::steady_clock;

struct Setup {
  std::unique_ptr<OcpProblem> problem;
  std::unique_ptr<FddpSolver> solver;
  std::vector<VectorX> xs0;
  std::vector<VectorU> us0;
};

Setup make_setup(int N) {
  Setup s;
  ReachOptions o;
  o.N = N;
  s.problem = make_reach_problem(o);
  s.solver = std::make_unique<FddpSolver>(iiwa14_robot());
  s.solver->init(*s.problem);
  VectorU g;
  iiwa14_robot().gravity(s.problem->x0.head<kNq>(), g);
  s.xs0.assign(static_cast<std::size_t>(N + 1), s.problem->x0);
  s.us0.assign(static_cast<std::size_t>(N), g);
  return s;
}

void report_tail(benchmark::State& state, std::vector<double>& t) {
  if (t.empty()) return;
  std::sort(t.begin(), t.end());
  state.counters["p50_us"] = t[t.size() / 2];
  state.counters["p99_us"] = t[std::min(t.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(t.size())))];
  state.counters["max_us"] = t.back();
}

// One FDDP iteration from the quasi-static guess (what a 1-iteration cold solve costs).
void fddp_iteration(benchmark::State& state, int N) {
  Setup s = make_setup(N);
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

// MPC with the paper's pick-and-place weights (targets 0.3 m apart, Tc = 2 s, per-node weights and
// targets updated every tick), so the robot keeps moving without restarts.
void mpc_tick_pick_place(benchmark::State& state, int N) {
  Setup s = make_setup(N);
  PickPlaceParams pp;
  pp.target_a = Vector3(0.45, 0.15, 1.0);
  pp.target_b = Vector3(0.45, -0.15, 1.0);
  pp.weight_scale = 10.0;
  apply_pick_place(*s.solver, pp, 0.0);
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
    apply_pick_place(*s.solver, pp, static_cast<double>(ticks) * dt);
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
void phase(benchmark::State& state, int N, Phase ph) {
  Setup s = make_setup(N);
  s.solver->solve(s.xs0, s.us0, false, 2);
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
}

void BM_fddp_iteration_n30(benchmark::State& st) { fddp_iteration(st, 30); }
void BM_fddp_iteration_n100(benchmark::State& st) { fddp_iteration(st, 100); }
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

}  // namespace

BENCHMARK(BM_fddp_iteration_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_iteration_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_iteration_warm_n30)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_iteration_warm_n100)->UseManualTime()->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_mpc_tick_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_mpc_tick_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_mpc_tick_pick_place_n30)->Unit(benchmark::kMicrosecond);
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
