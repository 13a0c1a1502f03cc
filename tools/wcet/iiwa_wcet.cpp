// iiwa-wcet: the closed-loop MPC's phases timed tick by tick for the timing analysis (tools/wcet/README.md).
// The controller of iiwa-mpc (the built-in task or --config, --horizon N) ticks the simulated arm in
// process, one tick per control period as the loop does (--back-to-back: without the pause); per tick it
// records the feedback phase (measurement in -> command out), the preparation, the whole tick, and
// inside the solver the derivative phase, the backward passes, the line search and the longest single
// rollout (SolverOptions::measure_phases), the passes done and whether the
// budget cut the tick. Conditions: --cold sweeps a buffer larger than the last-level cache before each
// tick (outside the timed span); --force drives every data-dependent loop to its bound
// (solver::WorstPath); --budget-us sets the compute budget; interference on the other cores is the
// caller's (tools/wcet/run.sh starts stress-ng). Preemption: each tick's thread context switches
// (getrusage RUSAGE_THREAD) and thread CPU time against wall time; a tick with a switch, or whose wall
// time exceeds its CPU time by more than --gap-us, is marked preempted (kept, flagged, never dropped).
// The thread's page faults per tick are recorded too (none expected: memory is locked and prefaulted).
//
// Output: --out FILE.csv (one line per tick) and FILE.json (the run: options, the real-time set-up,
// the cache sizes, counts, fallback ticks). Exit codes: 0 measured, 1 the controller's start-up solve
// failed, 2 bad options, 3 real-time set-up failed in enforce mode, 4 I/O error.
#include <sys/resource.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <unistd.h>
#include <vector>

#include "control/mpc.hpp"
#include "rt/clock.hpp"
#include "rt/setup.hpp"
#include "rt/setup_json.hpp"
#include "shell/exit_code.hpp"
#include "shell/options.hpp"
#include "shell/report_file.hpp"
#include "shell/task_file.hpp"
#include "sim/robot_sim.hpp"
#include "solver/iiwa_robot.hpp"

namespace {

using nlohmann::json;

struct Options {
  std::string config;  // empty: the built-in task
  int horizon = 30;
  long long samples = 10000;
  long long warmup = 500;
  bool cold = false;
  bool force = false;
  double budget_us = 0.0;
  std::size_t sweep_mib = 0;  // 0: 2 x the last-level cache, at least 64 MiB
  double gap_us = 10.0;
  bool back_to_back = false;
  std::string out;
  shell::RealtimeOptions rt;
};

struct Sample {
  std::int64_t feedback_ns, prepare_ns, tick_ns;
  double derivatives_us, backward_us, line_search_us, rollout_us;
  int forward_passes, backward_passes;
  bool budget_cut;
  std::int64_t switches, faults, cpu_ns;
};

std::int64_t thread_cpu_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

struct ThreadCounts {
  std::int64_t switches, faults;  // voluntary + involuntary context switches; minor + major page faults
};
ThreadCounts thread_counts() noexcept {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return {u.ru_nvcsw + u.ru_nivcsw, u.ru_minflt + u.ru_majflt};
}

long cache_size(int name) noexcept {
  const long v = sysconf(name);
  return v > 0 ? v : 0;
}

// The cache sweep: a read-modify-write of every cache line of a buffer larger than the last-level
// cache, so that the tick after it starts with the controller's data (and the unified levels' code)
// evicted. L1i and the TLBs' code entries are not flushed by a data sweep.
class CacheSweep {
 public:
  explicit CacheSweep(std::size_t bytes) : buf_(bytes / sizeof(std::uint64_t), 1) {}
  void run() noexcept {
    for (std::size_t i = 0; i < buf_.size(); i += 8) buf_[i] += 1;  // 8 x 8 bytes = one 64-byte line
    sink_ = sink_ + buf_[buf_.size() / 2];
  }
  std::size_t bytes() const noexcept { return buf_.size() * sizeof(std::uint64_t); }

 private:
  std::vector<std::uint64_t> buf_;
  volatile std::uint64_t sink_ = 0;
};

std::size_t sweep_bytes(const Options& o) {
  if (o.sweep_mib > 0) return o.sweep_mib << 20;
  const std::size_t llc = static_cast<std::size_t>(cache_size(_SC_LEVEL3_CACHE_SIZE));
  return std::max<std::size_t>(2 * llc, std::size_t{64} << 20);
}

// One tick of the controller on the arm, timed; the arm's step is not.
bool timed_tick(control::MpcController& c, sim::RobotSim& arm, double t, Sample& s) noexcept {
  const sim::Measurement& m = arm.measurement();
  control::Command cmd;
  const ThreadCounts n0 = thread_counts();
  const std::int64_t cpu0 = thread_cpu_ns();
  const std::int64_t t0 = rt::monotonic_ns();
  const control::TickStatus st = c.feedback(t, {m.q, m.v}, cmd);
  const std::int64_t t1 = rt::monotonic_ns();
  c.prepare();
  const std::int64_t t2 = rt::monotonic_ns();
  s.cpu_ns = thread_cpu_ns() - cpu0;
  const ThreadCounts n1 = thread_counts();
  s.switches = n1.switches - n0.switches;
  s.faults = n1.faults - n0.faults;
  s.feedback_ns = t1 - t0;
  s.prepare_ns = t2 - t1;
  s.tick_ns = t2 - t0;
  const control::MpcTickInfo& i = c.last_tick();
  s.derivatives_us = i.derivatives_us;
  s.backward_us = i.backward_us;
  s.line_search_us = i.line_search_us;
  s.rollout_us = i.rollout_max_us;
  s.forward_passes = i.forward_passes;
  s.backward_passes = i.backward_passes;
  s.budget_cut = i.budget_cut;
  arm.step(cmd.tau - cmd.gravity);
  return st == control::TickStatus::Ok;
}

bool write_samples(const std::string& path, const std::vector<Sample>& v, double gap_us) {
  std::ofstream f(path);
  f << "tick,feedback_ns,prepare_ns,tick_ns,derivatives_ns,backward_ns,line_search_ns,rollout_ns,"
       "forward_passes,backward_passes,budget_cut,switches,cpu_ns,preempted,page_faults\n";
  for (std::size_t k = 0; k < v.size(); ++k) {
    const Sample& s = v[k];
    const bool preempted = s.switches > 0 || static_cast<double>(s.tick_ns - s.cpu_ns) > gap_us * 1e3;
    char line[320];
    std::snprintf(line, sizeof line, "%zu,%lld,%lld,%lld,%.0f,%.0f,%.0f,%.0f,%d,%d,%d,%lld,%lld,%d,%lld\n", k,
                  static_cast<long long>(s.feedback_ns), static_cast<long long>(s.prepare_ns),
                  static_cast<long long>(s.tick_ns), s.derivatives_us * 1e3, s.backward_us * 1e3,
                  s.line_search_us * 1e3, s.rollout_us * 1e3, s.forward_passes, s.backward_passes,
                  s.budget_cut ? 1 : 0, static_cast<long long>(s.switches), static_cast<long long>(s.cpu_ns),
                  preempted ? 1 : 0, static_cast<long long>(s.faults));
    f << line;
  }
  return static_cast<bool>(f);
}

json run_json(const Options& o, const control::TaskConfig& task, const rt::RtSetupReport& rt_report,
              std::size_t sweep, long long fallbacks) {
  json j;
  j["tool"] = "iiwa-wcet";
  j["isa"] = rt::isa_info();
  j["code_pages"] = rt::code_pages_at_start();
  j["horizon"] = o.horizon;
  j["samples"] = o.samples;
  j["warmup"] = o.warmup;
  j["cold"] = o.cold;
  j["force"] = o.force;
  j["budget_us"] = o.budget_us;
  j["period_us"] = task.control_period_s * 1e6;
  j["gap_us"] = o.gap_us;
  j["back_to_back"] = o.back_to_back;
  j["sweep_bytes"] = o.cold ? json(sweep) : json(nullptr);
  j["cache_bytes"] = {{"l1d", cache_size(_SC_LEVEL1_DCACHE_SIZE)}, {"l1i", cache_size(_SC_LEVEL1_ICACHE_SIZE)},
                      {"l2", cache_size(_SC_LEVEL2_CACHE_SIZE)}, {"l3", cache_size(_SC_LEVEL3_CACHE_SIZE)}};
  j["fallback_ticks"] = fallbacks;
  j["rt"] = rt_report;
  return j;
}

control::MpcParams wcet_params(const Options& o, const control::TaskConfig& task) {
  control::MpcParams p = task.mpc;
  p.measure_phases = true;
  p.iteration_cutoff_s = o.budget_us * 1e-6;
  if (o.force) {
    p.force.reject_trials = true;
    p.force.max_regularisation = true;
    p.force.box_qp_max_iterations = true;
  }
  return p;
}

shell::ExitCode run(const Options& o) {
  std::optional<task::ConfigDocument> doc;
  control::TaskConfig task;
  if (!shell::load_controller_task(o.config, {"ocp.horizon=" + std::to_string(o.horizon)}, 1e-3, "iiwa-wcet", doc, task))
    return shell::ExitCode::BadUsage;
  control::MpcController c(wcet_params(o, task), solver::iiwa14_robot(), task.task);
  sim::SimConfig sc;
  sc.control_dt = task.control_period_s;
  sim::RobotSim arm(sc);
  arm.reset(task.initial.q, task.initial.v);
  const std::size_t sweep = sweep_bytes(o);
  std::unique_ptr<CacheSweep> cache = o.cold ? std::make_unique<CacheSweep>(sweep) : nullptr;
  std::vector<Sample> samples(static_cast<std::size_t>(o.samples));
  if (!c.init(task.initial)) {
    std::cerr << "iiwa-wcet: the MPC's initial solve failed\n";
    return shell::ExitCode::Failed;
  }
  rt::RtConfig cfg = o.rt.config();
  cfg.prefault_heap_bytes = 0;  // the sweep buffer and the samples are allocated and touched already
  const rt::RtSetupReport rt_report = rt::setup_realtime_reporting(cfg, "iiwa-wcet");
  if (rt_report.must_abort()) return shell::ExitCode::RealtimeSetup;
  long long fallbacks = 0;
  Sample s{};
  const double dt = task.control_period_s;
  const std::int64_t period_ns = std::llround(dt * 1e9);
  std::int64_t next = rt::monotonic_ns();
  for (long long k = 0; k < o.warmup + o.samples; ++k) {
    if (cache) cache->run();
    if (!timed_tick(c, arm, static_cast<double>(k) * dt, s)) ++fallbacks;
    if (k >= o.warmup) samples[static_cast<std::size_t>(k - o.warmup)] = s;
    // Paced like the loop: the next tick at the next period boundary (a tick, sweep and arm step longer
    // than the period start the next one at once).
    next += period_ns;
    const std::int64_t now = rt::monotonic_ns();
    if (o.back_to_back || next <= now) next = now;
    else rt::sleep_until_monotonic_ns(next);
  }
  if (!write_samples(o.out + ".csv", samples, o.gap_us)) {
    std::cerr << "iiwa-wcet: cannot write " << o.out << ".csv\n";
    return shell::ExitCode::IoError;
  }
  const shell::ExitCode rc = shell::write_report("iiwa-wcet", o.out + ".json", run_json(o, task, rt_report, sweep, fallbacks));
  if (rc != shell::ExitCode::Ok) return rc;
  // Fallback ticks are measured too (a budget that cuts every preparation makes the MPC fall back and
  // restart, mpc.hpp): counted in the JSON, not a failure of the measurement.
  if (fallbacks > 0) std::cerr << "iiwa-wcet: note: " << fallbacks << " fallback ticks\n";
  return shell::ExitCode::Ok;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"iiwa-wcet: the closed-loop MPC's phases timed per tick (cold caches, forced worst path, budget)"};
  app.add_option("--config", o.config, "task file (default: the built-in robot/tasks/pick_place.yaml)");
  app.add_option("--horizon", o.horizon, "N, the OCP's nodes")->check(CLI::Range(1, 128));
  app.add_option("--samples", o.samples, "timed ticks")->check(CLI::Range(1LL, 10000000LL));
  app.add_option("--warmup", o.warmup, "ticks before the timed ones")->check(CLI::Range(0LL, 10000000LL));
  app.add_flag("--cold", o.cold, "sweep a buffer larger than the last-level cache before each tick");
  app.add_option("--sweep-mib", o.sweep_mib, "sweep buffer, MiB (default 2 x L3, at least 64)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{65536}));
  app.add_flag("--force", o.force, "force every data-dependent loop to its bound (solver::WorstPath)");
  app.add_option("--budget-us", o.budget_us, "the tick's compute budget (iteration cutoff), us; 0 = none")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--gap-us", o.gap_us, "wall minus thread CPU time that marks a tick preempted, us")
      ->check(CLI::Range(0.0, 1e6));
  app.add_flag("--back-to-back", o.back_to_back, "run the ticks back to back (default: one per control period)");
  app.add_option("--out", o.out, "output prefix: PREFIX.csv (per tick) and PREFIX.json (the run)")->required();
  shell::add_realtime_options(app, o.rt, false);
  if (const auto rc = shell::parse_command_line(app, argc, argv)) return shell::code(*rc);
  return shell::code(run(o));
}
