// The product's control tick: MpcController::tick (closed loop, the pick-and-place task of
// robot/tasks/pick_place.yaml) on the simulated arm, one tick per benchmark iteration. The simulated
// arm's step is not timed (manual time: only the tick). The arm keeps moving between the targets, so
// this is the distribution a 1 kHz run sees (iiwa-sim reports the same from whole runs). Counters:
// the tick's p50/p99/p99.9/max, the feedback phase's (measurement in -> command out, fb_*_us) and the
// budget cuts per tick. `/threads:2`: the derivative phase split with a node worker on another CPU
// (bench_threads.hpp); wake_*_us its wake-up (release to the start of its job), worker_misses.
//
// mpc_controller_tick/cl_n30_observer: the closed loop with the disturbance observer on
// (control/disturbance_observer.hpp).
//
// mpc_controller_tick/panda_cl_n30: the same tick on the Franka Panda (robot/tasks/panda_pick_place.yaml,
// its simulated arm), to compare with cl_n30 side by side; mpc_controller_tick/ur5_cl_n30: on the UR5
// (robot/tasks/ur5_pick_place.yaml), the 6-joint controller and simulated arm.
//
// mpc_controller_tick_slow_node: the same with an injected slow node (the solver's test hook busy-waits
// in one node's dynamics linearisation, on every 10th tick), with and without a compute budget: the
// compute time distribution a stalled node gives, and what the budget cut makes of it. (A node that
// stalls past the budget on every tick leaves the MPC without a complete preparation: it then commands
// the last gains along a trajectory that is only rolled out, until that diverges and the fallback and
// restart take over. The budget bounds the tick; it cannot make up for permanent overload.)
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <robots/registry.hpp>
#include <string>
#include <chrono>
#include <control/mpc.hpp>
#include <control/task_config.hpp>
#include <solver/iiwa_robot.hpp>
#include <rt/cycle_stats.hpp>
#include <sim/robot_sim.hpp>
#include <vector>

#include "bench_threads.hpp"

namespace {

using Clock = std::chrono::steady_clock;

struct SlowNode {
  int node = -1;
  double delay_us = 0.0;
  int every = 1;  // stall every n-th linearisation of the node (about every n-th tick)
  int count = 0;
};

void slow_node_hook(int node, void* user) noexcept {
  auto* s = static_cast<SlowNode*>(user);
  if (node != s->node || s->count++ % s->every != 0) return;
  const auto end = Clock::now() + std::chrono::duration<double, std::micro>(s->delay_us);
  while (Clock::now() < end) {
  }
}

void add_summary(benchmark::State& state, const char* prefix, std::vector<std::int64_t> t) {
  const std::string p(prefix);
  if (!t.empty()) {  // p90 (nearest rank): where every 10th tick's stall shows
    std::vector<std::int64_t> sorted = t;
    std::sort(sorted.begin(), sorted.end());
    const auto rank = static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(sorted.size())));
    state.counters[p + "p90_us"] = 1e-3 * static_cast<double>(sorted[std::max<std::size_t>(rank, 1) - 1]);
  }
  const rt::LatencySummary s = rt::summarize_exact(std::move(t));  // the project's one percentile definition
  state.counters[p + "p50_us"] = s.p50_us;
  state.counters[p + "p99_us"] = s.p99_us;
  state.counters[p + "p999_us"] = s.p999_us;
  state.counters[p + "max_us"] = s.max_us;
}

// The robot's task file.
const char* task_file_of(const robots::Robot& r) {
  if (r.name == "iiwa14") return IIWA_DEFAULT_TASK;
  return r.name == "panda" ? PANDA_TASK : UR5_TASK;
}

// The task file's MPC in the benchmark's mode.
template <int Nq>
control::generic::MpcParams<Nq> tick_params(const control::generic::TaskConfig<Nq>& task, bool closed_loop,
                                            double budget_us, bool observer) {
  using MpcParams = control::generic::MpcParams<Nq>;
  MpcParams p = task.mpc;
  p.mode = closed_loop ? MpcParams::Mode::ClosedLoop : MpcParams::Mode::OpenLoop;
  p.iteration_cutoff_s = budget_us * 1e-6;
  p.observer.enabled = observer;
  p.observer.delay_ticks = 0;  // the arm below applies each command over the next tick
  return p;
}

// The tick of a Nq-joint robot.
template <int Nq>
void robot_controller_tick(benchmark::State& state, int N, bool closed_loop, double budget_us, SlowNode slow,
                           int threads, bool observer, const char* robot_name) {
  const robots::Robot& robot_of = robots::get(robot_name, Nq);
  control::generic::TaskConfig<Nq> task =
      control::generic::load_task_config<Nq>(task_file_of(robot_of), {"ocp.horizon=" + std::to_string(N)}, robot_of);
  control::generic::MpcController<Nq> c(tick_params(task, closed_loop, budget_us, observer),
                                        *robot_of.arm<Nq>().model, task.task);
  if (slow.node >= 0) c.set_node_hook(slow_node_hook, &slow);
  bench::BenchWorker bw;
  if (threads == 2) {
    std::string why;
    if (!bw.start(why) || !c.set_node_worker(&bw.worker)) {
      state.SkipWithError(("no node worker: " + why).c_str());
      return;
    }
  }
  sim::generic::SimConfig<Nq> sc;
  sc.control_dt = task.control_period_s;
  sc.robot = &robot_of;
  sim::generic::RobotSim<Nq> robot(sc);
  robot.reset(task.initial.q, task.initial.v);
  c.init(task.initial);
  std::vector<std::int64_t> t, fb;
  t.reserve(1 << 20);
  fb.reserve(1 << 20);
  long i = 0;
  for (auto _ : state) {
    const sim::generic::Measurement<Nq>& m = robot.measurement();
    solver::generic::VectorQ<Nq> tau;
    const auto t0 = Clock::now();
    const control::TickStatus st = c.tick(static_cast<double>(i) * task.control_period_s, {m.q, m.v}, tau);
    const auto t1 = Clock::now();
    if (st != control::TickStatus::Ok) {  // a fallback tick is not an MPC tick
      const std::string why = std::string("the MPC fell back at tick ") + std::to_string(i) + " (" +
                              solver::to_string(c.last_tick().solver_status) + ", " +
                              std::to_string(c.stats().budget_cuts) + " budget cuts, " +
                              std::to_string(c.stats().prepare_failures) + " failed preparations before)";
      state.SkipWithError(why.c_str());
      break;
    }
    state.SetIterationTime(std::chrono::duration<double>(t1 - t0).count());
    if (t.size() < t.capacity()) {
      t.push_back(std::chrono::duration_cast<std::chrono::nanoseconds>(t1 - t0).count());
      fb.push_back(std::llround(c.last_tick().feedback_s * 1e9));
    }
    robot.step(tau);
    ++i;
    if (threads == 2) {
      bw.collect();
      if (bw.busy()) bw.wait_idle();  // manual time: untimed
    }
  }
  c.set_node_worker(nullptr);
  add_summary(state, "", std::move(t));
  add_summary(state, "fb_", std::move(fb));
  state.counters["budget_cuts_per_tick"] =
      static_cast<double>(c.stats().budget_cuts) / static_cast<double>(std::max<long>(i, 1));
  if (threads == 2) {
    add_summary(state, "wake_", std::move(bw.wake_ns));
    state.counters["worker_misses"] = static_cast<double>(c.stats().worker_misses);
    state.counters["busy_waits"] = static_cast<double>(bw.busy_waits);
  }
}

// The tick of a 7-joint robot (the iiwa's rows, the Panda's).
void mpc_controller_tick(benchmark::State& state, int N, bool closed_loop, double budget_us = 0.0,
                         SlowNode slow = {}, int threads = 1, bool observer = false, const char* robot_name = "iiwa14") {
  robot_controller_tick<7>(state, N, closed_loop, budget_us, slow, threads, observer, robot_name);
}

// The tick of a 6-joint robot (the UR5's row).
void six_joint_controller_tick(benchmark::State& state, int N, bool closed_loop, const char* robot_name) {
  robot_controller_tick<6>(state, N, closed_loop, 0.0, SlowNode{}, 1, false, robot_name);
}

BENCHMARK_CAPTURE(mpc_controller_tick, cl_n30, 30, true)->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_controller_tick, cl_n30_threads2, 30, true, 0.0, SlowNode{}, 2)
    ->Name("mpc_controller_tick/cl_n30/threads:2")->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_controller_tick, cl_n100_threads2, 100, true, 0.0, SlowNode{}, 2)
    ->Name("mpc_controller_tick/cl_n100/threads:2")->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_controller_tick, panda_cl_n30, 30, true, 0.0, SlowNode{}, 1, false, "panda")
    ->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(six_joint_controller_tick, ur5_cl_n30, 30, true, "ur5")
    ->Name("mpc_controller_tick/ur5_cl_n30")->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_controller_tick, ol_n30, 30, false)->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
// With the disturbance observer (offset-free MPC, the task file's gains): its update in the preparation.
BENCHMARK_CAPTURE(mpc_controller_tick, cl_n30_observer, 30, true, 0.0, SlowNode{}, 1, true)
    ->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_controller_tick, cl_n100, 100, true)->UseManualTime()->Iterations(10000)->Unit(benchmark::kMicrosecond);
// Node 10's linearisation stalls 250 us on every 10th tick (a normal tick: ~60-110 us at N = 30 here):
// without a budget and with 200 us.
BENCHMARK_CAPTURE(mpc_controller_tick, cl_n30_no_budget, 30, true, 0.0, SlowNode{10, 250.0, 10})
    ->Name("mpc_controller_tick_slow_node/cl_n30_no_budget")->UseManualTime()->Iterations(5000)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(mpc_controller_tick, cl_n30_budget200, 30, true, 200.0, SlowNode{10, 250.0, 10})
    ->Name("mpc_controller_tick_slow_node/cl_n30_budget200")->UseManualTime()->Iterations(5000)->Unit(benchmark::kMicrosecond);

}  // namespace
