// The product's control tick: MpcController::tick (closed loop, the pick-and-place task of
// robot/tasks/pick_place.yaml) on the simulated arm, one tick per benchmark iteration. The simulated
// arm's step is not timed (manual time: only the tick). The arm keeps moving between the targets, so
// this is the distribution a 1 kHz run sees (iiwa-sim reports the same from whole runs).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <control/mpc.hpp>
#include <control/task_config.hpp>
#include <sim/robot_sim.hpp>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

void mpc_controller_tick(benchmark::State& state, int N, bool closed_loop) {
  control::TaskConfig task = control::load_task_config(IIWA_DEFAULT_TASK, {"ocp.horizon=" + std::to_string(N)});
  control::MpcParams p = task.mpc;
  p.mode = closed_loop ? control::MpcParams::Mode::ClosedLoop : control::MpcParams::Mode::OpenLoop;
  control::MpcController c(p);
  sim::RobotSim robot(task.sim);
  robot.reset(task.initial.q, task.initial.v);
  c.init(task.initial);
  std::vector<double> t;
  t.reserve(1 << 20);
  long i = 0;
  for (auto _ : state) {
    const sim::Measurement& m = robot.measurement();
    iiwa14::VectorQ tau;
    const auto t0 = Clock::now();
    c.tick(static_cast<double>(i) * task.sim.control_dt, {m.q, m.v}, tau);
    const auto t1 = Clock::now();
    const double s = std::chrono::duration<double>(t1 - t0).count();
    state.SetIterationTime(s);
    if (t.size() < t.capacity()) t.push_back(1e6 * s);
    robot.step(tau);
    ++i;
  }
  std::sort(t.begin(), t.end());
  if (!t.empty()) {
    auto at = [&](double q) { return t[std::min(t.size() - 1, static_cast<std::size_t>(q * static_cast<double>(t.size())))]; };
    state.counters["p50_us"] = at(0.5);
    state.counters["p99_us"] = at(0.99);
    state.counters["p999_us"] = at(0.999);
    state.counters["max_us"] = t.back();
  }
}

BENCHMARK_CAPTURE(mpc_controller_tick, cl_n30, 30, true)->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_controller_tick, ol_n30, 30, false)->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_controller_tick, cl_n100, 100, true)->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);

}  // namespace
