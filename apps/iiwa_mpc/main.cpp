// iiwa-mpc: the deployable controller. One static binary: the MPC (closed loop by default, open-loop
// MPC or TSID selectable) in a SCHED_FIFO loop on absolute CLOCK_MONOTONIC deadlines, against
//   --transport fri : the FRI client role, as on the real robot: binds UDP --port, waits for the
//                     robot's monitoring messages and answers each one to its sender;
//   --transport sim : the simulated arm in-process (bring-up without a robot).
// Start-up (allocates): options, task config, controller, socket, log thread, then the real-time
// set-up (rt/setup.hpp: mlockall, prefault, SCHED_FIFO, affinity, dma latency), the wait for the
// robot and the controller's initial solve. The loop then performs no allocation, no lock, no
// printing and no blocking I/O other than non-blocking socket calls; a SPSC ring hands one record per
// cycle to the CSV log thread. Deadline policy: the solver stops at the time budget (anytime
// iterations; the tick uses the best policy it has); a missed period is counted and skipped.
//
// Exit codes: 0 ok, 1 the run ended badly (connection lost, controller fallback), 2 bad options or
// config, 3 real-time set-up failed in enforce mode, 4 transport or output error.
#include <malloc.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <closed_loop/closed_loop.hpp>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <rt/cycle_stats.hpp>
#include <rt/cyclictest_format.hpp>
#include <rt/log_writer.hpp>
#include <rt/periodic.hpp>
#include <rt/report_json.hpp>
#include <rt/rusage.hpp>
#include <rt/setup.hpp>
#include <rt/setup_json.hpp>
#include <rt/spsc_ring.hpp>
#include <sim/robot_sim.hpp>

#include "../common/alloc_count.hpp"
#include "../common/load_task.hpp"
#include "fri_transport.hpp"

namespace {

using nlohmann::json;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

struct Options {
  std::string transport = "fri";
  std::string bind = "0.0.0.0";
  int port = 30200;
  std::string controller = "cl";
  std::string config;  // empty: the built-in pick-and-place task
  std::vector<std::string> sets;
  double rate_hz = 1000.0;
  int horizon = -1, iterations = -1;
  double time_budget_us = -1;
  int priority = 80;
  int cpu = -1;
  long long cycles = -1;
  double duration_s = 10.0;
  std::string rt_mode = "warn";
  bool dma_latency = true;
  std::string report_path, log_path, histogram_path;
  double connect_timeout_s = 60.0;
  double lost_timeout_s = 1.0;
  long long warmup_cycles = 1000;
  double velocity_cutoff_hz = 200.0;
  int log_cpu = -1;
};

// One record per cycle for the CSV log thread (trivially copyable).
struct LogRecord {
  std::uint64_t cycle;
  double t;
  std::int64_t wakeup_ns, compute_ns, io_ns, slack_ns, phase_shift_ns;
  std::uint32_t missed;
  std::uint8_t fresh, commanded, fallback, state;
  double q[7], tau_cmd[7];
};

void format_record(const LogRecord& r, std::string& line) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%llu,%.6f,%lld,%lld,%lld,%lld,%lld,%u,%u,%u,%u,%u",
                static_cast<unsigned long long>(r.cycle), r.t, static_cast<long long>(r.wakeup_ns),
                static_cast<long long>(r.compute_ns), static_cast<long long>(r.io_ns), static_cast<long long>(r.slack_ns),
                static_cast<long long>(r.phase_shift_ns), r.missed, r.fresh, r.commanded, r.fallback, r.state);
  line += buf;
  for (const double* a : {r.q, r.tau_cmd})
    for (int j = 0; j < 7; ++j) {
      std::snprintf(buf, sizeof buf, ",%.7g", a[j]);
      line += buf;
    }
}


int run(const Options& o) {
  // ---------------------------------------------------------------- start-up (may allocate)
  std::vector<std::string> sets = o.sets;
  if (o.horizon > 0) sets.push_back("ocp.horizon=" + std::to_string(o.horizon));
  if (o.iterations > 0) sets.push_back("mpc.iterations=" + std::to_string(o.iterations));
  const double period_s = 1.0 / o.rate_hz;
  // Deadline policy: the solver's budget defaults to 60 % of the period.
  sets.push_back("mpc.time_budget_us=" + std::to_string(o.time_budget_us >= 0 ? o.time_budget_us : 0.6e6 * period_s));
  control::TaskConfig task;
  if (!app::load_task(o.config, sets, "iiwa-mpc", task)) return 2;
  // The loop's period is the control period (the sim section, optional, may say otherwise).
  task.sim.control_dt = period_s;
  task.mpc.control_dt = period_s;
  if (const char* bad = control::validate(task.mpc)) {
    std::cerr << "iiwa-mpc: --rate " << o.rate_hz << " Hz does not fit the task (MPC parameter '" << bad
              << "'; the period must not exceed ocp.node_dt)\n";
    return 2;
  }
  std::unique_ptr<control::Controller> ctrl;
  try {
    ctrl = closed_loop::make_controller(task, o.controller);
  } catch (const std::exception& e) {
    std::cerr << "iiwa-mpc: " << e.what() << "\n";
    return 2;
  }
  const auto* mpc = dynamic_cast<const control::MpcController*>(ctrl.get());
  const bool use_fri = o.transport == "fri";
  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(1e9 * period_s));
  const long long max_cycles = o.cycles > 0 ? o.cycles : std::llround(o.duration_s * o.rate_hz);

  iiwa_mpc::FriTransportConfig fc;
  fc.bind_host = o.bind;
  fc.port = static_cast<std::uint16_t>(o.port);
  fc.velocity_cutoff_hz = o.velocity_cutoff_hz;
  fc.rx_window_ns = period_ns / 2;
  iiwa_mpc::FriTransport fri_t(fc);
  std::unique_ptr<sim::RobotSim> robot;
  std::string error;
  if (use_fri) {
    if (!fri_t.open(error)) {
      std::cerr << "iiwa-mpc: " << error << "\n";
      return 4;
    }
  } else {
    robot = std::make_unique<sim::RobotSim>(task.sim);
    if (task.has_push) robot->set_push(task.push);
    robot->reset(task.initial.q, task.initial.v);
  }

  rt::CycleStatsConfig sc;
  sc.sample_capacity = static_cast<std::size_t>(std::min<long long>(max_cycles, 2'000'000));
  rt::CycleStats stats(sc);
  rt::SpscRing<LogRecord> ring(1 << 14);
  rt::LogWriterOptions lo;
  lo.cpu = o.log_cpu;
  rt::LogWriter<LogRecord> log(ring, o.log_path,
                               "cycle,t,wakeup_ns,compute_ns,io_ns,slack_ns,phase_shift_ns,missed,fresh,commanded,fallback,session_state,"
                               "q1,q2,q3,q4,q5,q6,q7,tau1,tau2,tau3,tau4,tau5,tau6,tau7",
                               format_record, lo);
  const bool logging = !o.log_path.empty();
  if (logging && !log.start(error)) {
    std::cerr << "iiwa-mpc: " << error << "\n";
    return 4;
  }
  std::vector<closed_loop::Arrival> arrivals;
  arrivals.reserve(static_cast<std::size_t>(o.duration_s / task.mpc.task.cycle_period * 2 + 16) +
                   static_cast<std::size_t>(max_cycles / 100));

  rt::RtConfig rc;
  rt::parse_mode(o.rt_mode, rc.mode);
  rc.priority = o.priority;
  rc.cpu = o.cpu;
  rc.dma_latency = o.dma_latency;
  const rt::RtSetupReport rt_report = rt::setup_realtime_reporting(rc, "iiwa-mpc");
  if (rt_report.must_abort()) return 3;

  // First state: the robot's first message (FRI) or the configured start (sim).
  control::JointState x0 = task.initial;
  if (use_fri) {
    std::cerr << "iiwa-mpc: waiting for the robot's monitoring messages on UDP port " << o.port << "\n";
    if (!fri_t.wait_for_robot(o.connect_timeout_s, error)) {
      std::cerr << "iiwa-mpc: " << error << "\n";
      return 4;
    }
    for (int j = 0; j < 7; ++j) x0.q(j) = fri_t.session().latest().measured_joint_position[static_cast<std::size_t>(j)];
    x0.v.setZero();
    std::cerr << "iiwa-mpc: robot at " << fri_t.session().robot().to_string().data() << ", session "
              << fri::to_string(fri_t.session().session_state()) << "\n";
  }
  if (!ctrl->init(x0)) {
    std::cerr << "iiwa-mpc: the controller cannot start from the robot's state\n";
    return 1;
  }

  // ---------------------------------------------------------------- the loop (no allocation)
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  rt::PeriodicTimer<> timer(period_ns);
  rt::CycleMeter meter;
  rt::RusageDelta usage_all, usage_steady;
  std::uint64_t allocs_all0 = app::operator_new_calls(), allocs_steady0 = allocs_all0;
  const auto heap0 = mallinfo2().uordblks;
  auto heap_steady0 = heap0;
  bool steady = false;
  closed_loop::ArrivalTracker arrival_tracker(task.mpc.task, period_s);
  long long commanded_cycles = 0, fallback_ticks = 0, fresh_cycles = 0;
  std::string status = "ok";
  std::int64_t last_rx_ns = rt::monotonic_ns();
  bool was_commanding = false;
  long long connection_lost_events = 0;
  iiwa14::VectorQ tau = iiwa14::VectorQ::Zero();
  iiwa_mpc::RxSample sample;
  sample.x = x0;
  sample.tau_measured.setZero();
  double t_sim = 0.0;
  double last_ee_error_mm = -1.0;

  usage_all.begin();
  timer.start();
  long long cycle = 0;
  for (; cycle < max_cycles && !g_stop.load(std::memory_order_relaxed); ++cycle) {
    if (!steady && cycle == o.warmup_cycles) {
      steady = true;
      usage_steady.begin();
      allocs_steady0 = app::operator_new_calls();
      heap_steady0 = mallinfo2().uordblks;
    }
    const rt::WakeResult w = timer.wait_next();
    meter.begin(w);
    bool fresh = true;
    if (use_fri) {
      const auto rx = fri_t.receive(w.deadline_ns, sample);
      fresh = rx == iiwa_mpc::FriTransport::Rx::Fresh;
      if (fresh) {
        last_rx_ns = rt::monotonic_ns();
      } else if (rx == iiwa_mpc::FriTransport::Rx::Lost) {
        if (was_commanding) ++connection_lost_events;
        was_commanding = false;
        if (rt::monotonic_ns() - last_rx_ns > static_cast<std::int64_t>(o.lost_timeout_s * 1e9)) {
          status = "connection_lost";
          break;
        }
      }
    } else {
      const sim::Measurement& m = robot->measurement();
      sample.t = t_sim;
      sample.x.q = m.q;
      sample.x.v = m.v;
    }
    bool commanded = false, fallback = false;
    if (fresh) {
      ++fresh_cycles;
      meter.compute_begin();
      const control::TickStatus st = ctrl->tick(sample.t, sample.x, tau);
      meter.compute_end();
      fallback = st == control::TickStatus::Fallback;
      if (fallback) ++fallback_ticks;
      if (use_fri) {
        fri_t.answer(tau, tau.allFinite(), commanded);
        was_commanding = was_commanding || commanded;
      } else {
        robot->step(tau);
        t_sim += period_s;
        commanded = true;
      }
      if (commanded) ++commanded_cycles;
      // Arrival at the end of each half cycle: end-effector error from the measured joints.
      if (closed_loop::Arrival a; arrival_tracker.update(sample.t, use_fri ? sample.x.q : robot->q(), a)) {
        last_ee_error_mm = a.ee_error_mm;
        if (arrivals.size() < arrivals.capacity()) arrivals.push_back(a);
      }
    }
    rt::CycleSample s = meter.end();
    stats.record(s);
    if (use_fri && fri_t.phase_correction_ns() != 0) timer.shift(fri_t.phase_correction_ns());
    if (logging) {
      LogRecord r{};
      r.cycle = static_cast<std::uint64_t>(cycle);
      r.t = sample.t;
      r.wakeup_ns = s.wakeup_ns;
      r.compute_ns = s.compute_ns;
      r.io_ns = s.io_ns;
      r.slack_ns = s.slack_ns;
      r.phase_shift_ns = use_fri ? fri_t.phase_correction_ns() : 0;
      r.missed = static_cast<std::uint32_t>(s.missed);
      r.fresh = fresh;
      r.commanded = commanded;
      r.fallback = fallback;
      r.state = use_fri ? static_cast<std::uint8_t>(fri_t.session().session_state()) : 4;
      for (int j = 0; j < 7; ++j) {
        r.q[j] = sample.x.q(j);
        r.tau_cmd[j] = tau(j);
      }
      ring.push(r);
    }
  }
  usage_all.end();
  if (steady) usage_steady.end();
  const std::uint64_t allocs_end = app::operator_new_calls();
  const auto heap_end = mallinfo2().uordblks;
  // ---------------------------------------------------------------- after the loop
  log.stop();
  if (g_stop.load()) status = status == "ok" ? "interrupted" : status;
  if (status == "ok" && fallback_ticks > 0) status = "fallback";
  if (status == "ok" && use_fri && commanded_cycles == 0) status = "never_commanded";

  json j;
  j["tool"] = "iiwa-mpc";
  j["transport"] = o.transport;
  j["controller"] = ctrl->name();
  j["config"] = task.source;
  j["rate_hz"] = o.rate_hz;
  j["horizon"] = o.controller == "tsid" ? 0 : task.mpc.horizon;
  j["iterations"] = o.controller == "tsid" ? 0 : task.mpc.max_iterations;
  j["time_budget_us"] = task.mpc.time_budget_s * 1e6;
  rt::add_cycle_stats(j, stats);
  j["fresh_cycles"] = fresh_cycles;
  j["commanded_cycles"] = commanded_cycles;
  if (use_fri) {
    const fri::ClientCounters& c = fri_t.session().counters();
    j["messages"] = {{"sent", fri_t.sent()},
                     {"received", c.received},
                     {"accepted", c.accepted},
                     {"lost", c.lost},
                     {"late", c.late},
                     {"malformed", c.malformed + fri_t.truncated()},
                     {"out_of_order", c.out_of_order},
                     {"duplicate", c.duplicate},
                     {"foreign", c.foreign},
                     {"resyncs", c.resyncs},
                     {"send_errors", fri_t.send_errors()},
                     {"cycles_without_message", fri_t.cycles_without_message()},
                     {"commands", c.commands_built},
                     {"replies_without_torque", c.replies_built}};
    j["session"] = {{"robot", std::string(fri_t.session().robot().to_string().data())},
                    {"final_state", fri::to_string(fri_t.session().session_state())},
                    {"connection_losses", c.connection_losses},
                    {"commanding_interrupted", connection_lost_events}};
  } else {
    j["messages"] = {{"sent", 0}, {"received", 0}, {"lost", 0}, {"late", 0}, {"malformed", 0}, {"out_of_order", 0}};
  }
  const rt::RusageCounters& us = steady ? usage_steady.thread() : usage_all.thread();
  j["warmup_cycles"] = o.warmup_cycles;
  j["page_faults"] = {{"minor", us.minor_faults}, {"major", us.major_faults},
                      {"scope", steady ? "loop thread, after warm-up" : "loop thread, whole loop (no warm-up reached)"},
                      {"whole_loop_minor", usage_all.thread().minor_faults},
                      {"whole_loop_major", usage_all.thread().major_faults}};
  j["context_switches"] = {{"voluntary", us.voluntary_switches}, {"involuntary", us.involuntary_switches}};
  j["allocations"] = steady ? allocs_end - allocs_steady0 : allocs_end - allocs_all0;
  j["allocations_whole_loop"] = allocs_end - allocs_all0;
  j["heap_in_use_delta_bytes"] = static_cast<long long>(heap_end) - static_cast<long long>(steady ? heap_steady0 : heap0);
  j["rt"] = rt_report;
  j["arrivals"] = json::array();
  for (const auto& a : arrivals)
    j["arrivals"].push_back({{"t", a.t}, {"target", std::string(1, a.target)}, {"ee_error_mm", a.ee_error_mm}});
  j["ee_error_mm"] = last_ee_error_mm >= 0 ? json(last_ee_error_mm) : json(nullptr);
  j["ee_error_definition"] = "end-effector distance to its target at the last half-cycle end (arrival) of the run";
  j["fallback_ticks"] = fallback_ticks;
  if (mpc) j["last_solver_status"] = iiwa_solver::to_string(mpc->last_tick().solver_status);
  if (logging) j["log"] = {{"file", o.log_path}, {"written", log.written()}, {"dropped", ring.drops()}};
  j["status"] = status;

  if (!o.histogram_path.empty() &&
      !rt::write_cyclictest_file(o.histogram_path, rt::to_cyclictest(stats.histogram(rt::Metric::Wakeup)), error)) {
    std::cerr << "iiwa-mpc: " << error << "\n";
    return 4;
  }
  const std::string text = j.dump(2) + "\n";
  if (!o.report_path.empty()) {
    std::ofstream f(o.report_path);
    f << text;
    if (!f) {
      std::cerr << "iiwa-mpc: cannot write " << o.report_path << "\n";
      return 4;
    }
  }
  const auto& cs = j["compute_us"];
  std::cerr << "iiwa-mpc: " << status << ": " << stats.cycles() << " cycles, " << stats.missed_periods()
            << " deadline misses, compute p50/p99/p99.9/max " << cs["p50"].get<double>() << "/" << cs["p99"].get<double>()
            << "/" << cs["p999"].get<double>() << "/" << cs["max"].get<double>() << " us, page faults "
            << us.minor_faults << "+" << us.major_faults << ", allocations " << j["allocations"].get<std::uint64_t>()
            << "\n";
  return status == "ok" || status == "interrupted" ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const int last_cpu = rt::cpu_count() - 1;
  CLI::App app{
      "iiwa-mpc: 1 kHz full-dynamics MPC for the KUKA LBR iiwa 14 (FRI client or in-process simulation).\n"
      "Example: iiwa-mpc --transport fri --port 30200 --duration 10 --rt warn --report report.json"};
  app.add_option("--transport", o.transport, "fri: FRI client over UDP (the robot sends, we answer); sim: in-process simulated arm")
      ->check(CLI::IsMember({"fri", "sim"}))->capture_default_str();
  app.add_option("--port", o.port, "UDP port to bind (FRI client port of the robot's configuration)")
      ->check(CLI::Range(1, 65535))->capture_default_str();
  app.add_option("--bind", o.bind, "local IPv4 address to bind")->capture_default_str();
  app.add_option("--controller", o.controller, "cl: closed-loop MPC; ol: open-loop MPC (+ joint PD); tsid: task-space inverse dynamics")
      ->check(CLI::IsMember({"cl", "ol", "tsid"}))->capture_default_str();
  app.add_option("--config", o.config, "task YAML (default: the built-in copy of robot/tasks/pick_place.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", o.sets, "override a config key, e.g. --set ocp.control_weight=1e-4 (repeatable)");
  app.add_option("--rate", o.rate_hz, "control rate in Hz (FRI: the robot's send rate)")
      ->check(CLI::Range(100.0, 4000.0))->capture_default_str();
  app.add_option("--horizon", o.horizon, "OCP nodes N (overrides ocp.horizon)")->check(CLI::Range(1, 128));
  app.add_option("--iterations", o.iterations, "max FDDP iterations per tick (overrides mpc.iterations)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--time-budget-us", o.time_budget_us, "solver time budget per tick in us (default 60 % of the period)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--priority", o.priority, "SCHED_FIFO priority of the loop thread")
      ->check(CLI::Range(1, 99))->capture_default_str();
  app.add_option("--cpu", o.cpu, "CPU to pin the loop thread to, -1 = no affinity")
      ->check(CLI::Range(-1, last_cpu))->capture_default_str();
  auto* cyc = app.add_option("--cycles", o.cycles, "number of loop cycles")->check(CLI::Range(1LL, 1000000000LL));
  app.add_option("--duration", o.duration_s, "run length in s (or give --cycles)")
      ->check(CLI::Range(1e-3, 1e7))->capture_default_str()->excludes(cyc);
  app.add_option("--rt", o.rt_mode, "real-time set-up: enforce (refuse to start if a step fails), warn, off")
      ->check(CLI::IsMember({"enforce", "warn", "off"}))->capture_default_str();
  app.add_flag("!--no-dma-latency", o.dma_latency, "do not hold /dev/cpu_dma_latency at 0");
  app.add_option("--report", o.report_path, "JSON report file");
  app.add_option("--log", o.log_path, "per-cycle CSV log (written by a non-real-time thread)");
  app.add_option("--histogram", o.histogram_path, "wake-up latency histogram file (cyclictest -h format)");
  app.add_option("--connect-timeout", o.connect_timeout_s, "FRI: give up if no robot message arrives within this many s (-1 = wait forever)")
      ->check(CLI::Range(-1.0, 1e6))->capture_default_str();
  app.add_option("--lost-timeout", o.lost_timeout_s, "FRI: end the run after the connection was lost this long (s)")
      ->check(CLI::Range(0.01, 1e6))->capture_default_str();
  app.add_option("--warmup-cycles", o.warmup_cycles, "cycles before page faults and allocations are counted")
      ->check(CLI::Range(0LL, 1000000000LL))->capture_default_str();
  app.add_option("--velocity-cutoff-hz", o.velocity_cutoff_hz, "FRI: low-pass cutoff of the joint-velocity estimate (0 = raw difference)")
      ->check(CLI::Range(0.0, 1e5))->capture_default_str();
  app.add_option("--log-cpu", o.log_cpu, "CPU of the log thread, -1 = any")->check(CLI::Range(-1, last_cpu));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  return run(o);
}
