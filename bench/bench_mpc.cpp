// The product's control tick: MpcController::tick (closed loop, the pick-and-place task of
// robot/tasks/pick_place.yaml) on the simulated arm, one tick per benchmark iteration. The simulated
// arm's step is not timed (manual time: only the tick). The arm keeps moving between the targets, so
// this is the distribution a 1 kHz run sees (iiwa-sim reports the same from whole runs).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <control/mpc.hpp>
#include <control/task_config.hpp>
#include <iiwa_solver/iiwa_robot.hpp>
#include <rt/cycle_stats.hpp>
#include <sim/robot_sim.hpp>
#include <vector>

namespace {

using Clock = std::chrono::steady_clock;

void mpc_controller_tick(benchmark::State& state, int N, bool closed_loop) {
  control::TaskConfig task = control::load_task_config(IIWA_DEFAULT_TASK, {"ocp.horizon=" + std::to_string(N)});
  control::MpcParams p = task.mpc;
  p.mode = closed_loop ? control::MpcParams::Mode::ClosedLoop : control::MpcParams::Mode::OpenLoop;
  control::MpcController c(p, iiwa_solver::iiwa14_robot());
  sim::SimConfig sc;
  sc.control_dt = task.control_period_s;
  sim::RobotSim robot(sc);
  robot.reset(task.initial.q, task.initial.v);
  c.init(task.initial);
  std::vector<std::int64_t> t;
  t.reserve(1 << 20);
  long i = 0;
  for (auto _ : state) {
    const sim::Measurement& m = robot.measurement();
    iiwa14::VectorQ tau;
    const auto t0 = Clock::now();
    const control::TickStatus st = c.tick(static_cast<double>(i) * task.control_period_s, {m.q, m.v}, tau);
    const auto t1 = Clock::now();
    if (st != control::TickStatus::Ok) {  // a fallback tick is not an MPC tick
      state.SkipWithError("the MPC fell back (no solve to time)");
      break;
    }
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    if (t.size() < t.capacity()) t.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count());
    robot.step(tau);
    ++i;
  }
  const rt::LatencySummary s = rt::summarize_exact(std::move(t));  // the project's one percentile definition
  state.counters["p50_us"] = s.p50_us;
  state.counters["p99_us"] = s.p99_us;
  state.counters["p999_us"] = s.p999_us;
  state.counters["max_us"] = s.max_us;
}

BENCHMARK_CAPTURE(mpc_controller_tick, cl_n30, 30, true)->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_controller_tick, ol_n30, 30, false)->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_controller_tick, cl_n100, 100, true)->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);

}  // namespace
