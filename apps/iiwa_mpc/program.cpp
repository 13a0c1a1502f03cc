// The controller program (program.hpp): start-up, the loop, the report.
#include "program.hpp"

#include <cmath>
#include <control/controller_factory.hpp>
#include <iostream>
#include <loop/control_loop.hpp>
#include <loop/cycle_log.hpp>
#include <nlohmann/json.hpp>
#include <rt/cpu_set.hpp>
#include <rt/cyclictest_format.hpp>
#include <rt/log_writer.hpp>
#include <rt/report_json.hpp>
#include <rt/spsc_ring.hpp>
#include <safety/command_guard.hpp>
#include <control/mpc.hpp>
#include <shell/heap_count.hpp>
#include <shell/node_worker.hpp>
#include <shell/options.hpp>
#include <shell/report_file.hpp>
#include <shell/stop_signal.hpp>
#include <shell/task_file.hpp>
#include <shell/task_options.hpp>
#include <robots/registry.hpp>
#include <task/arrivals.hpp>

#include "report.hpp"

namespace iiwa_mpc {

namespace {

using nlohmann::json;
using shell::ExitCode;

struct Options {
  std::string transport;
  shell::TaskOptions task;
  double rate_hz = 1000.0;
  shell::RealtimeOptions rt;
  shell::RunLength length{10.0, -1};
  std::string report_path, log_path, histogram_path;
  double connect_timeout_s = 60.0;
  double lost_timeout_s = 1.0;
  int log_cpu = -1;
  double max_deadline_miss_ratio = 1e-3;
  std::string pace = "realtime";
};

void add_run_options(CLI::App& app, Options& o, bool offers_unpaced) {
  shell::add_rate_option(app, o.rate_hz, "control rate (FRI: the robot's send rate; the period must not exceed the task's ocp.node_dt)");
  shell::add_realtime_options(app, o.rt);
  shell::add_thread_options(app, o.rt);
  shell::add_run_length(app, o.length);
  shell::add_report_option(app, o.report_path);
  app.add_option("--log", o.log_path, "per-cycle CSV log (written by a non-real-time thread; loop/cycle_log.hpp)");
  app.add_option("--histogram", o.histogram_path, "wake-up latency histogram file (cyclictest -h format)");
  app.add_option("--connect-timeout", o.connect_timeout_s, "give up if the robot's first measurement does not come within this many s (-1 = wait forever)")
      ->check(CLI::Range(-1.0, 1e6))->capture_default_str();
  app.add_option("--lost-timeout", o.lost_timeout_s, "end the run after the connection was lost this long (s)")
      ->check(CLI::Range(0.01, 1e6))->capture_default_str();
  app.add_option("--max-deadline-miss-ratio", o.max_deadline_miss_ratio,
                 "fraction of the periods an ok run may miss (above: status degraded)")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  app.add_option("--log-cpu", o.log_cpu, "CPU of the log thread, -1 = any")->check(CLI::Range(-1, rt::cpu_count() - 1));
  if (offers_unpaced)
    app.add_option("--pace", o.pace,
                   "realtime: one cycle per period; none: cycles back to back (only with a transport the robot does not "
                   "pace: soak tests; wake-up and slack figures are then meaningless)")
        ->check(CLI::IsMember({"realtime", "none"}))->capture_default_str();
}

// Everything the loop of an N-joint robot needs, built before it starts (allocates).
template <int N>
struct Setup {
  std::optional<task::ConfigDocument> doc;  // the task file
  control::generic::TaskConfig<N> task;
  const robots::Robot* robot = nullptr;   // --robot (robots/registry.hpp)
  const solver::generic::RobotModel<N>* model = nullptr;
  control::ControllerKind kind = control::ControllerKind::ClosedLoopMpc;
  std::unique_ptr<control::generic::Controller<N>> controller;
  std::unique_ptr<loop::generic::Transport<N>> transport;
  std::unique_ptr<safety::generic::CommandGuard<N>> guard;
  control::generic::MpcController<N>* mpc = nullptr;  // the controller when it is an MPC (before any hook wraps it)
  // --threads 2: declared after the controller, so that it is joined before the controller goes.
  solver::NodeWorker worker;
  shell::NodeWorkerStart threads;
};

// The robot (one of N joints with a model: another joint count is refused naming it), the task for it with
// the command line's overrides and the control period.
template <int N>
bool load(const Options& o, const char* program, Setup<N>& s) {
  try {
    s.robot = &robots::get(o.task.robot, N);
  } catch (const std::exception& e) {
    std::cerr << program << ": --robot: " << e.what() << "\n";
    return false;
  }
  s.model = s.robot->template arm<N>().model;
  shell::TaskOptions t = o.task;
  const double period_s = 1.0 / o.rate_hz;
  // Deadline policy: no new iteration after 60 % of the period unless told otherwise.
  if (t.iteration_cutoff_us < 0) t.iteration_cutoff_us = 0.6e6 * period_s;
  return shell::generic::load_controller_task<N>(t.config, t.overrides(), period_s, program, s.doc, s.task, *s.robot);
}

template <int N>
ExitCode build(const Options& o, const ProgramSpec& spec, Setup<N>& s) {
  if (!load(o, spec.name, s)) return ExitCode::BadUsage;
  try {
    s.kind = control::controller_kind(o.task.controller);
    s.controller = control::make_controller(s.task, s.kind, *s.model);
    s.mpc = dynamic_cast<control::generic::MpcController<N>*>(s.controller.get());
    for (const auto& k : spec.transports)
      if (o.transport == k->name()) s.transport = k->make(s.task, *s.doc);
    safety::generic::GuardConfig<N> gc = s.task.guard;
    gc.robot_adds_gravity = s.transport->robot_adds_gravity();
    s.guard = std::make_unique<safety::generic::CommandGuard<N>>(gc, s.robot->template arm<N>().limits, *s.model);
  } catch (const std::exception& e) {
    std::cerr << spec.name << ": " << e.what() << "\n";
    return ExitCode::BadUsage;
  }
  if (o.pace == "none" && s.transport->paced_by_robot()) {
    std::cerr << spec.name << ": --pace none runs cycles back to back: not with --transport " << o.transport
              << " (the robot sets the pace)\n";
    return ExitCode::BadUsage;
  }
  std::string error;
  if (spec.hooks && !spec.hooks->wrap(s.controller, s.transport, s.task.control_period_s, error)) {
    std::cerr << spec.name << ": " << error << "\n";
    return ExitCode::BadUsage;
  }
  return ExitCode::Ok;
}

// The period the worker sleeps between its jobs by (NodeWorker::set_idle_sleep): one derivative phase per
// tick; with several iterations per tick (several phases) it spins (0).
template <int N>
double worker_period_s(const Setup<N>& s) { return s.task.mpc.max_iterations == 1 ? s.task.control_period_s : 0.0; }

// --threads 2: the node worker, handed to the MPC (the TSID has no node pass: one thread, a warning).
template <int N>
ExitCode start_threads(const Options& o, const char* program, const std::vector<int>& allowed, Setup<N>& s) {
  if (o.rt.threads == 2 && s.mpc == nullptr) {
    s.threads.threads_requested = 2;
    s.threads.warning = "the TSID controller has no node pass";
    std::cerr << program << ": warning: --threads 2: " << s.threads.warning << "; running one thread\n";
    return ExitCode::Ok;
  }
  if (const ExitCode rc = shell::start_node_worker(program, o.rt, allowed, worker_period_s(s), s.worker, s.threads); rc != ExitCode::Ok) return rc;
  if (s.threads.threads == 2 && !s.mpc->set_node_worker(&s.worker)) {
    std::cerr << program << ": the controller refused the node worker\n";
    return ExitCode::Failed;
  }
  return ExitCode::Ok;
}

// The robot's first measurement and the controller's initial solve from it.
template <int N>
ExitCode connect(const Options& o, const char* program, Setup<N>& s, loop::generic::Measurement<N>& first) {
  std::cerr << program << ": waiting for " << s.transport->describe_start() << "\n";
  std::string error;
  if (!s.transport->start(o.connect_timeout_s, first, error)) {
    std::cerr << program << ": " << error << "\n";
    return ExitCode::IoError;
  }
  std::cerr << program << ": " << s.transport->describe() << "\n";
  if (!s.controller->init(first.x)) {
    std::cerr << program << ": the controller cannot start from the robot's state\n";
    return ExitCode::Failed;
  }
  return ExitCode::Ok;
}

// Arrivals at the task's checkpoints: the end-effector error from the measured joints.
struct ArrivalLog {
  task::ArrivalTracker tracker;
  std::vector<task::Arrival> arrivals;
  double last_ee_error_mm = -1.0;
  template <int N>
  ArrivalLog(const control::generic::TaskConfig<N>& task, long long max_cycles)
      : tracker(*task.task, task.control_period_s) {
    arrivals.reserve(static_cast<std::size_t>(
                         task::ArrivalTracker::count(*task.task, static_cast<double>(max_cycles) * task.control_period_s)) + 16);
  }
  template <int N>
  void update(double t, const solver::generic::VectorQ<N>& q, const solver::generic::RobotModel<N>& model) noexcept {
    if (!tracker.due(t)) return;
    solver::Vector3 p;
    model.ee_position(q, p);
    const task::Arrival a = tracker.arrive(t, p);
    last_ee_error_mm = a.ee_error_mm;
    if (arrivals.size() < arrivals.capacity()) arrivals.push_back(a);
  }
};

// The loop itself: from the first measurement to the last cycle. Clock: the real one, or rt::UnpacedClock
// (--pace none: cycles back to back).
template <class Clock, int N>
LoopResult run_loop(const Options& o, Setup<N>& s, const loop::generic::Measurement<N>& first, rt::CycleStats& stats,
                    loop::LoopMonitor& monitor, rt::SpscRing<loop::generic::CycleRecord<N>>* ring) {
  const control::generic::TaskConfig<N>& task = s.task;
  loop::generic::ControlCycle<N, Clock> cycle(*s.transport, *s.controller, *s.guard, first);
  rt::PeriodicTimer<Clock> timer(std::llround(1e9 * task.control_period_s));
  loop::LoopOptions lo;
  lo.max_cycles = o.length.max_cycles(o.rate_hz);
  lo.lost_timeout_ns = std::llround(o.lost_timeout_s * 1e9);
  lo.stop = &shell::install_stop_signals();
  LoopResult out;
  ArrivalLog arrivals(task, lo.max_cycles);
  out.stop = loop::run_control_loop(cycle, timer, stats, monitor, lo, [&](const loop::generic::CycleRecord<N>& r) noexcept {
    if (r.rx == loop::RxStatus::Fresh) arrivals.update(r.task_t, cycle.measurement().x.q, *s.model);
    if (r.commanded) {
      out.command_latency.record(r.latency_ns, r.cycle);
      out.command_ready.record(r.ready_ns, r.cycle);
    }
    if (ring != nullptr) ring->push(r);
  });
  out.cycle = cycle.counters();
  s.transport->stop();
  out.arrivals = std::move(arrivals.arrivals);
  out.last_ee_error_mm = arrivals.last_ee_error_mm;
  return out;
}

template <int N>
loop::Verdict judge(const Options& o, const Setup<N>& s, const LoopResult& out, const rt::CycleStats& stats) {
  loop::HealthCounts h;
  h.stop = out.stop;
  h.cycles = stats.cycles();
  h.deadline_misses = stats.missed_periods();
  h.commanding_interrupted = out.cycle.commanding_interrupted;
  h.guard_trips = s.guard->counters().trips;
  h.fallback_ticks = out.cycle.fallback_ticks;
  h.never_commanded = s.transport->paced_by_robot() && out.cycle.commanded == 0;
  h.robot_safety_stops = s.transport->counters().safety_stops;
  return loop::judge(h, {o.max_deadline_miss_ratio});
}

// The loop with its log thread and statistics, from the real-time set-up to the report.
template <int N>
ExitCode run(const Options& o, const ProgramSpec& spec, Setup<N>& s) {
  rt::CycleStatsConfig sc;
  sc.sample_capacity = rt::recent_sample_capacity(o.length.max_cycles(o.rate_hz));
  rt::CycleStats stats(sc);
  rt::SpscRing<loop::generic::CycleRecord<N>> ring(1 << 14);
  rt::LogWriterOptions lopt;
  lopt.cpu = o.log_cpu;
  rt::LogWriter<loop::generic::CycleRecord<N>> log(ring, o.log_path, loop::cycle_log_header(N),
                                                   loop::generic::format_cycle<N>, lopt);
  const bool logging = !o.log_path.empty();
  std::string error;
  if (logging && !log.start(error)) {
    std::cerr << spec.name << ": " << error << "\n";
    return ExitCode::IoError;
  }
  std::string affinity_error;
  const std::vector<int> allowed = rt::allowed_cpus(affinity_error);  // before --cpu pins this thread
  loop::LoopReport lr = shell::start_realtime(spec.name, o.rate_hz, o.rt);
  if (lr.rt.must_abort()) return ExitCode::RealtimeSetup;
  if (const ExitCode rc = start_threads(o, spec.name, allowed, s); rc != ExitCode::Ok) return rc;
  loop::generic::Measurement<N> first;
  if (const ExitCode rc = connect(o, spec.name, s, first); rc != ExitCode::Ok) return rc;
  loop::LoopMonitor monitor(o.rt.warmup_cycles, &shell::heap_allocations);
  rt::SpscRing<loop::generic::CycleRecord<N>>* r = logging ? &ring : nullptr;
  LoopResult out = o.pace == "none" ? run_loop<rt::UnpacedClock>(o, s, first, stats, monitor, r)
                                 : run_loop<rt::MonotonicClock>(o, s, first, stats, monitor, r);
  log.stop();
  out.verdict = judge(o, s, out, stats);
  lr.stop = out.stop;
  lr.verdict = out.verdict;
  lr.monitor = &monitor;
  const ReportInputs<N> in{spec.name, o.transport, s.kind == control::ControllerKind::Tsid, s.task, *s.controller,
                        *s.transport, *s.guard};
  json j = make_report(in, out, stats, lr);
  shell::node_worker_json(j["threads"], s.threads, s.worker);
  if (logging) j["log"] = {{"file", o.log_path}, {"written", log.written()}, {"dropped", ring.drops()}};
  return write_outputs(in, out, stats, lr, j, o.report_path, o.histogram_path);
}

// The program for an N-joint robot, from the transport's construction to the exit code.
template <int N>
ExitCode run_for(const Options& o, const ProgramSpec& spec) {
  Setup<N> s;
  if (const ExitCode rc = build(o, spec, s); rc != ExitCode::Ok) return rc;
  return run(o, spec, s);
}

// The robot's joint count picks the program, once (an unknown robot or one without a model: its error;
// another joint count: refused by robots::get naming both).
ExitCode run_robot(const Options& o, const ProgramSpec& spec) {
  int dof = 0;
  try {
    dof = robots::get(o.task.robot).dof;
  } catch (const std::exception& e) {
    std::cerr << spec.name << ": --robot: " << e.what() << "\n";
    return ExitCode::BadUsage;
  }
  return dof == 6 ? run_for<6>(o, spec) : run_for<7>(o, spec);
}

}  // namespace

int run_program(const ProgramSpec& spec, int argc, char** argv) {
  Options o;
  o.transport = spec.transports.front()->name();
  CLI::App app{spec.description};
  std::vector<std::string> names;
  std::string help;
  for (const auto& k : spec.transports) {
    names.push_back(k->name());
    help += (help.empty() ? "" : "; ") + std::string(k->help());
  }
  app.add_option("--transport", o.transport, help)->check(CLI::IsMember(names))->capture_default_str();
  for (const auto& k : spec.transports) k->add_options(app);
  shell::add_task_options(app, o.task, "60 % of the period");
  shell::add_robot_option(app, o.task);
  add_run_options(app, o, spec.offers_unpaced);
  if (spec.hooks) spec.hooks->add_options(app);
  if (const auto rc = shell::parse_command_line(app, argc, argv)) return shell::code(*rc);
  return shell::code(run_robot(o, spec));
}

}  // namespace iiwa_mpc
