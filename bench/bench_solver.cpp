// FDDP benchmarks on the public reach problem (shared/reference/reach_public.json, built in by
// make_reach_problem): one full iteration (derivatives + backward + line search from the quasi-static
// guess), a warm-started MPC tick (x0 moved along the closed loop, 1 iteration per call), and each phase.
// The iteration / MPC benchmarks also report the median, p99 and max of the individual calls (µs).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <vector>

#include "iiwa_solver/fddp.hpp"
#include "iiwa_solver/iiwa_robot.hpp"
#include "iiwa_solver/node.hpp"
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

// MPC: converge once, then each call moves x0 one step along the closed loop (the plan's first control
// applied to the model), shifts the warm start and runs one iteration. The loop restarts every 150 ticks.
void mpc_tick(benchmark::State& state, int N) {
  Setup s = make_setup(N);
  s.solver->solve(s.xs0, s.us0, false);
  const std::vector<VectorX> xs_conv(s.solver->xs().begin(), s.solver->xs().end());
  const std::vector<VectorU> us_conv(s.solver->us().begin(), s.solver->us().end());
  const RobotModel& robot = iiwa14_robot();
  std::vector<double> t;
  t.reserve(1 << 20);
  int tick = 0;
  for (auto _ : state) {
    if (++tick == 150) {
      state.PauseTiming();
      tick = 0;
      s.solver->set_x0(s.problem->x0);
      s.solver->solve(xs_conv, us_conv, true, 0);
      state.ResumeTiming();
    }
    const auto t0 = Clock::now();
    VectorX x1;
    running_calc(robot, s.solver->problem().node(0), s.solver->problem().dt, s.solver->problem().x0,
                 s.solver->us()[0], x1);
    s.solver->set_x0(x1);
    s.solver->shift_warm_start();
    benchmark::DoNotOptimize(s.solver->solve(1));
    const auto t1 = Clock::now();
    if (t.size() < t.capacity()) t.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
  }
  report_tail(state, t);
}

// Phases at the state of a converged solve.
enum class Phase { Calc, Derivatives, Backward, Forward };
void phase(benchmark::State& state, int N, Phase ph) {
  Setup s = make_setup(N);
  s.solver->solve(s.xs0, s.us0, false, 2);
  s.solver->compute_derivatives();
  s.solver->backward_pass();
  for (auto _ : state) {
    switch (ph) {
      case Phase::Calc:
        benchmark::DoNotOptimize(s.solver->calc());
        break;
      case Phase::Derivatives:
        benchmark::DoNotOptimize(s.solver->compute_derivatives());
        break;
      case Phase::Backward:
        benchmark::DoNotOptimize(s.solver->backward_pass());
        break;
      case Phase::Forward:
        benchmark::DoNotOptimize(s.solver->forward_pass(1.0));
        break;
    }
  }
}

void BM_fddp_iteration_n30(benchmark::State& st) { fddp_iteration(st, 30); }
void BM_fddp_iteration_n100(benchmark::State& st) { fddp_iteration(st, 100); }
void BM_mpc_tick_n30(benchmark::State& st) { mpc_tick(st, 30); }
void BM_mpc_tick_n100(benchmark::State& st) { mpc_tick(st, 100); }
void BM_fddp_phase_calc_n30(benchmark::State& st) { phase(st, 30, Phase::Calc); }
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
BENCHMARK(BM_mpc_tick_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_mpc_tick_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_calc_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_derivatives_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_backward_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_forward_n30)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_calc_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_derivatives_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_backward_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_phase_forward_n100)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_fddp_cold_solve_reach_n30)->Unit(benchmark::kMicrosecond);
