// iiwa-mpc: the deployable controller. One static binary: the MPC (closed loop by default, open-loop
// MPC or TSID selectable) in a SCHED_FIFO loop on absolute CLOCK_MONOTONIC deadlines, behind one
// transport (loop/transport.hpp):
//   --transport fri : the FRI client role, as on the real robot: binds UDP --port, waits for the
//                     robot's monitoring messages and answers each one to its sender;
//   --transport sim : the simulated arm in-process (bring-up without a robot);
//   --transport can : the CANopen master of seven CiA 402 drives on a SocketCAN CAN FD bus (--can-if, e.g.
//                     vcan0 with iiwa-drive-sim behind it): NMT, SDO configuration, enable, then SYNC /
//                     feedback / command every cycle with the whole torque (no gravity added by the
//                     drives); --can-log writes the bus in candump -L format from a non-real-time thread.
// Start-up (allocates): options, task config, controller, guard, transport, log thread, the real-time
// set-up (rt/setup.hpp), the wait for the robot and the controller's initial solve. Then the loop
// (loop/control_loop.hpp): every cycle is measurement -> guard -> controller -> guard -> command ->
// log record, with no allocation, lock, printing or blocking I/O; a SPSC ring hands the records to the
// CSV log thread. The command is sent right after the controller's feedback phase (u0 from the prepared
// policy, a few us); the preparation for the next cycle runs after the send. Deadline policy: the tick's
// compute is cut where it can be once the budget (--iteration-cutoff-us, default 60 % of the period) has
// passed, counted as a budget cut; a missed period is counted and skipped. Then the report (JSON).
//
// Status (report and exit code, loop/report.hpp): 0 ok; 5 degraded (it ran, with session
// interruptions, guard trips, controller fallbacks or deadline misses above --max-deadline-miss-ratio,
// each counted in status_reasons); 1 failed (connection lost, never commanded, a robot safety stop, the
// controller cannot start); 2 bad options or config; 3 real-time set-up failed in enforce mode; 4
// transport or output error.
// TEST HOOK: --inject-fault KIND@START[+DURATION][:VALUE[:JOINT]] (loop/fault_injection.hpp) wraps the
// controller / the transport to inject a NaN command, a compute stall or a measurement spike (the fault
// campaign, tools/faults). Never on a robot.
#include <CLI/CLI.hpp>
#include <atomic>
#include <safety/command_guard.hpp>
#include <control/controller_factory.hpp>
#include <csignal>
#include <cstdio>
#include <fstream>
#include <solver/iiwa_robot.hpp>
#include <iostream>
#include <can/socketcan.hpp>
#include <loop/can_transport.hpp>
#include <loop/control_loop.hpp>
#include <loop/fault_injection.hpp>
#include <loop/fri_transport.hpp>
#include <loop/sim_transport.hpp>
#include <nlohmann/json.hpp>
#include <rt/cyclictest_format.hpp>
#include <rt/log_writer.hpp>
#include <rt/report_json.hpp>
#include <rt/spsc_ring.hpp>
#include <task/arrivals.hpp>

#include "heap_count.hpp"
#include "sim_task.hpp"

namespace {

using nlohmann::json;
using solver::kNq;

std::atomic<bool> g_stop{false};
extern "C" void on_signal(int) { g_stop.store(true); }

struct Options {
  std::string transport = "fri";
  std::string fri_version = "1.15";
  bool fri_detect_framing = false;
  std::string bind = "0.0.0.0";
  int port = 30200;
  std::string controller = "cl";
  std::string config;  // empty: the built-in pick-and-place task
  std::vector<std::string> sets;
  double rate_hz = 1000.0;
  int horizon = -1, iterations = -1;
  double iteration_cutoff_us = -1;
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
  double max_deadline_miss_ratio = 1e-3;
  std::string pace = "realtime";
  // --transport can
  std::string can_if = "vcan0", can_log_path;
  int can_heartbeat_ms = 20;
  double can_heartbeat_timeout_ms = 0.0;  // 0: the producer time + 10 periods
  int can_watchdog_cycles = 3, can_feedback_timeout = 2;
  double can_rx_window = 0.8, can_quick_stop_damping = 10.0;
  std::vector<std::string> inject_faults;  // TEST HOOK (loop/fault_injection.hpp)
};


constexpr const char* kLogHeader =
    "cycle,t,task_t,wakeup_ns,compute_ns,io_ns,slack_ns,latency_ns,phase_shift_ns,missed,fresh,commanded,fallback,hold,"
    "limited,session_state,q1,q2,q3,q4,q5,q6,q7,tau1,tau2,tau3,tau4,tau5,tau6,tau7";

void format_record(const loop::CycleRecord& r, std::string& line) {
  char buf[256];
  const rt::CycleSample& s = r.sample;
  std::snprintf(buf, sizeof buf, "%llu,%.6f,%.6f,%lld,%lld,%lld,%lld,%lld,%lld,%llu,%d,%d,%d,%d,%d,%u",
                static_cast<unsigned long long>(r.cycle), r.t, r.task_t, static_cast<long long>(s.wakeup_ns),
                static_cast<long long>(s.compute_ns), static_cast<long long>(s.io_ns), static_cast<long long>(s.slack_ns),
                static_cast<long long>(r.latency_ns), static_cast<long long>(r.phase_shift_ns),
                static_cast<unsigned long long>(s.missed), r.rx == loop::RxStatus::Fresh, r.commanded,
                r.rx == loop::RxStatus::Fresh && r.tick == control::TickStatus::Fallback, r.hold, r.limited, r.state);
  line += buf;
  for (const double* a : {r.q, r.tau_sent})
    for (int j = 0; j < kNq; ++j) {
      std::snprintf(buf, sizeof buf, ",%.7g", a[j]);
      line += buf;
    }
}

// The task with the command line's overrides and the control period (exit code 2 on error).
bool load(const Options& o, app::ProgramTask& pt) {
  std::vector<std::string> sets = o.sets;
  if (o.horizon > 0) sets.push_back("ocp.horizon=" + std::to_string(o.horizon));
  if (o.iterations > 0) sets.push_back("mpc.iterations=" + std::to_string(o.iterations));
  const double period_s = 1.0 / o.rate_hz;
  // Deadline policy: no new iteration after 60 % of the period unless told otherwise.
  sets.push_back("mpc.iteration_cutoff_us=" +
                 std::to_string(o.iteration_cutoff_us >= 0 ? o.iteration_cutoff_us : 0.6e6 * period_s));
  if (!app::load_task(o.config, sets, "iiwa-mpc", pt)) return false;
  if (!app::set_control_period(pt, period_s)) {
    std::cerr << "iiwa-mpc: --rate " << o.rate_hz << " Hz does not fit the task (the period must not exceed ocp.node_dt = "
              << pt.task.mpc.node_dt << " s)\n";
    return false;
  }
  return true;
}

// Everything the loop needs, built before it starts (allocates).
struct Setup {
  app::ProgramTask pt;
  const solver::RobotModel* model = &solver::iiwa14_robot();
  control::ControllerKind kind = control::ControllerKind::ClosedLoopMpc;
  std::unique_ptr<control::Controller> controller;
  std::unique_ptr<sim::RobotSim> robot;  // --transport sim only
  std::unique_ptr<loop::Transport> transport;
  std::unique_ptr<safety::CommandGuard> guard;
  // --transport can: the socket and the bus log (ring + writer thread)
  std::unique_ptr<can::SocketCanPort> can_port;
  std::unique_ptr<rt::SpscRing<can::LoggedFrame>> can_ring;
  std::unique_ptr<rt::LogWriter<can::LoggedFrame>> can_log;
  loop::FriTransport* fri = nullptr;  // the FRI transport (also when wrapped by the test hook)
  loop::CanTransport* can = nullptr;  // the drive bus master (also when wrapped by the test hook)
  const control::Controller* real_controller = nullptr;  // the controller itself (not the test hook)
  const loop::FaultInjectingController* injected_controller = nullptr;  // TEST HOOK, when enabled
  const loop::FaultInjectingTransport* injected_transport = nullptr;
  std::vector<loop::FaultSpec> faults;
};

// The bus master from the task (limits, period) and the options; its candump log.
void make_can_transport(const Options& o, Setup& s) {
  const control::TaskConfig& task = s.pt.task;
  loop::CanTransportConfig cc;
  cc.interface = o.can_if;
  cc.period_s = task.control_period_s;
  cc.rx_window = o.can_rx_window;
  cc.heartbeat_ms = o.can_heartbeat_ms;
  cc.heartbeat_timeout_ms = o.can_heartbeat_timeout_ms > 0 ? o.can_heartbeat_timeout_ms
                                                           : o.can_heartbeat_ms + 10e3 * task.control_period_s;
  cc.watchdog_cycles = o.can_watchdog_cycles;
  cc.feedback_timeout_cycles = o.can_feedback_timeout;
  cc.quick_stop_damping = o.can_quick_stop_damping;
  cc.torque_rate_limit = task.guard.torque_rate_limit;
  for (std::size_t j = 0; j < static_cast<std::size_t>(kNq); ++j) {
    cc.rated_torque_nm[j] = iiwa14::kEffortLimit[j];
    cc.max_torque_nm[j] = std::min(iiwa14::kEffortLimit[j], task.guard.torque_limit(static_cast<int>(j)));
  }
  if (!o.can_log_path.empty()) {
    s.can_ring = std::make_unique<rt::SpscRing<can::LoggedFrame>>(1 << 16);
    cc.log = s.can_ring.get();
    const std::string ifname = o.can_if;
    s.can_log = std::make_unique<rt::LogWriter<can::LoggedFrame>>(
        *s.can_ring, o.can_log_path, "", [ifname](const can::LoggedFrame& r, std::string& line) {
          char buf[can::kCandumpLineMax];
          line.append(buf, can::format_candump(r.frame, ifname.c_str(), buf, sizeof buf));
        });
  }
  s.can_port = std::make_unique<can::SocketCanPort>();
  auto can = std::make_unique<loop::CanTransport>(cc, *s.can_port);
  s.can = can.get();
  s.transport = std::move(can);
}

// TEST HOOK: wrap the controller and the transport with the fault injectors (--inject-fault).
bool wrap_for_faults(const Options& o, Setup& s) {
  for (const std::string& text : o.inject_faults) {
    loop::FaultSpec f;
    std::string why;
    if (!loop::parse_fault_spec(text, f, why)) {
      std::cerr << "iiwa-mpc: --inject-fault '" << text << "': " << why << "\n";
      return false;
    }
    s.faults.push_back(f);
  }
  if (s.faults.empty()) return true;
  auto c = std::make_unique<loop::FaultInjectingController>(std::move(s.controller), s.faults);
  s.injected_controller = c.get();
  s.controller = std::move(c);
  auto t = std::make_unique<loop::FaultInjectingTransport>(std::move(s.transport), s.faults, s.pt.task.control_period_s);
  s.injected_transport = t.get();
  s.transport = std::move(t);
  std::cerr << "iiwa-mpc: TEST HOOK: " << s.faults.size() << " injected fault(s) enabled (--inject-fault)\n";
  return true;
}

int build(const Options& o, Setup& s) {
  if (!load(o, s.pt)) return 2;
  if (o.pace == "none" && o.transport != "sim") {
    std::cerr << "iiwa-mpc: --pace none runs cycles back to back: only with --transport sim (a robot sets the pace)\n";
    return 2;
  }
  const control::TaskConfig& task = s.pt.task;
  try {
    s.kind = control::controller_kind(o.controller);
    s.controller = control::make_controller(task, s.kind, *s.model);
    if (o.transport == "fri") {
      loop::FriTransportConfig fc;
      fc.bind_host = o.bind;
      fc.port = static_cast<std::uint16_t>(o.port);
      fri::parse_version(o.fri_version, fc.version);  // checked by the option parser
      fc.detect_framing = o.fri_detect_framing;
      fc.velocity_cutoff_hz = o.velocity_cutoff_hz;
      fc.phase.rx_window_ns = std::llround(0.5e9 * task.control_period_s);
      auto fri = std::make_unique<loop::FriTransport>(fc);
      s.fri = fri.get();
      s.transport = std::move(fri);
    } else if (o.transport == "can") {
      make_can_transport(o, s);
    } else {
      s.robot = std::make_unique<sim::RobotSim>(s.pt.sim.config);
      if (s.pt.sim.has_push) s.robot->set_push(s.pt.sim.push);
      s.transport = std::make_unique<loop::SimTransport>(*s.robot, task.initial, s.pt.sim.velocity_cutoff_hz);
    }
    safety::GuardConfig gc = task.guard;
    gc.robot_adds_gravity = s.transport->robot_adds_gravity();
    s.guard = std::make_unique<safety::CommandGuard>(gc, solver::iiwa14_limits(), *s.model);
  } catch (const std::exception& e) {
    std::cerr << "iiwa-mpc: " << e.what() << "\n";
    return 2;
  }
  s.real_controller = s.controller.get();
  return wrap_for_faults(o, s) ? 0 : 2;
}

// The first measurement (FRI: the robot's first message) and the controller's initial solve from it.
int connect(const Options& o, Setup& s, loop::Measurement& first) {
  std::string error;
  if (o.transport == "fri")
    std::cerr << "iiwa-mpc: waiting for the robot's monitoring messages on UDP port " << o.port << "\n";
  if (o.transport == "can") {
    if (!s.can_port->open(o.can_if.c_str(), nullptr, 0, true)) {
      std::cerr << "iiwa-mpc: " << s.can_port->error() << "\n";
      return 4;
    }
    if (s.can_log && !s.can_log->start(error)) {
      std::cerr << "iiwa-mpc: " << error << "\n";
      return 4;
    }
    std::cerr << "iiwa-mpc: bus master on " << o.can_if << ", waiting for the heartbeats of 7 drives\n";
  }
  if (!s.transport->start(o.connect_timeout_s, first, error)) {
    std::cerr << "iiwa-mpc: " << error << "\n";
    return 4;
  }
  if (s.fri != nullptr) {
    const loop::FriTransport& fri = *s.fri;
    const fri::FramingDetection& det = fri.session().detection();
    std::cerr << "iiwa-mpc: robot at " << fri.session().robot().to_string().data() << ", session "
              << s.transport->state_name() << ", FRI " << fri::to_string(fri.session().version())
              << (det.done ? std::string(" (framing detected: ") + fri::to_string(det.found) + ")" : std::string()) << "\n";
  }
  if (!s.controller->init(first.x)) {
    std::cerr << "iiwa-mpc: the controller cannot start from the robot's state\n";
    return 1;
  }
  return 0;
}

struct Outcome {
  loop::StopReason stop = loop::StopReason::Completed;
  loop::Verdict verdict;
  std::vector<task::Arrival> arrivals;
  double last_ee_error_mm = -1.0;
  loop::CycleCounters cycle;
  // Measurement in -> command out of every commanding cycle (1 us bins up to 10 ms).
  rt::LatencyHistogram command_latency{10000, 0};
  rt::LatencyHistogram command_ready{10000, 0};  // measurement in -> command handed to send()
};

json controller_section(const Setup& s, const Options& o, const Outcome& out) {
  const control::TaskConfig& task = s.pt.task;
  const bool tsid = s.kind == control::ControllerKind::Tsid;
  json j;
  j["transport"] = o.transport;
  j["controller"] = s.controller->name();
  j["config"] = task.source;
  j["horizon"] = tsid ? 0 : task.mpc.horizon;
  j["iterations"] = tsid ? 0 : task.mpc.max_iterations;
  j["iteration_cutoff_us"] = task.mpc.iteration_cutoff_s * 1e6;
  j["fresh_cycles"] = out.cycle.fresh;
  j["commanded_cycles"] = out.cycle.commanded;
  j["fallback_ticks"] = out.cycle.fallback_ticks;
  j["budget_cuts"] = out.cycle.budget_cuts;
  j["task_clock_held_cycles"] = out.cycle.task_clock_held;
  j["command_latency_us"] = rt::summarize_histogram(out.command_latency);
  j["command_latency_definition"] =
      "measurement received -> command sent (guard + controller feedback + guard + send) per commanding cycle; "
      "the controller's preparation runs after the send";
  j["command_ready_us"] = rt::summarize_histogram(out.command_ready);
  j["command_ready_definition"] = "measurement received -> command handed to send() (guard + feedback + guard)";
  if (const auto* mpc = dynamic_cast<const control::MpcController*>(s.real_controller)) {
    j["last_solver_status"] = solver::to_string(mpc->last_tick().solver_status);
    const control::MpcStats& ms = mpc->stats();
    j["mpc_stats"] = {{"ticks", ms.ticks}, {"fallback_ticks", ms.fallback_ticks}, {"budget_cuts", ms.budget_cuts},
                      {"prepare_failures", ms.prepare_failures}, {"restarts", ms.restarts}};
  }
  j["arrivals"] = json::array();
  for (const auto& a : out.arrivals)
    j["arrivals"].push_back({{"t", a.t}, {"target", std::string(1, a.target)}, {"ee_error_mm", a.ee_error_mm}});
  j["ee_error_mm"] = out.last_ee_error_mm >= 0 ? json(out.last_ee_error_mm) : json(nullptr);
  j["ee_error_definition"] = "end-effector distance to its target at the last half-cycle end (arrival) of the run";
  if (s.injected_controller != nullptr) {  // TEST HOOK
    json faults = json::array();
    for (const loop::FaultSpec& f : s.faults) faults.push_back(f.text);
    const loop::InjectionCounters& c = s.injected_controller->counters();
    j["test_hook"] = {{"inject_fault", faults},
                      {"nan_ticks", c.nan_ticks},
                      {"stall_ticks", c.stall_ticks},
                      {"spikes", s.injected_transport->counters_injected().spikes},
                      {"note", "faults injected on purpose (--inject-fault): a test run, not a controller result"}};
  }
  return j;
}

json guard_section(const safety::CommandGuard& g) {
  const safety::GuardCounters& c = g.counters();
  json by_reason = json::object();
  for (int r = 1; r < safety::kNumGuardReasons; ++r)
    by_reason[safety::to_string(static_cast<safety::GuardReason>(r))] = c.trips_by_reason[static_cast<std::size_t>(r)];
  auto event = [](const safety::GuardEvent& e) {
    return e.reason == safety::GuardReason::None
               ? json(nullptr)
               : json{{"cycle", e.cycle}, {"joint", e.joint < 0 ? json(nullptr) : json(iiwa14::kJointNames[static_cast<std::size_t>(e.joint)])},
                      {"reason", safety::to_string(e.reason)}, {"value", std::isfinite(e.value) ? json(e.value) : json("non-finite")}};
  };
  return {{"trips", c.trips},           {"trips_by_reason", by_reason},     {"hold_cycles", c.hold_cycles},
          {"clamped_cycles", c.clamped_cycles}, {"rate_limited_cycles", c.rate_limited_cycles},
          {"clamped_by_joint", c.clamped}, {"rate_limited_by_joint", c.rate_limited},
          {"first_trip", event(c.first_trip)}, {"last_trip", event(c.last_trip)},
          {"torque_limit", std::vector<double>(g.torque_limit().data(), g.torque_limit().data() + kNq)},
          {"torque_rate_limit_per_cycle", g.config().torque_rate_limit * g.config().period_s}};
}

}  // namespace

namespace {

// The loop itself: from the first measurement to the last cycle. Clock: the real one, or rt::UnpacedClock
// (--pace none: cycles back to back).
template <class Clock>
Outcome run_loop(const Options& o, Setup& s, const loop::Measurement& first, rt::CycleStats& stats,
                 loop::LoopMonitor& monitor, rt::SpscRing<loop::CycleRecord>* ring) {
  const control::TaskConfig& task = s.pt.task;
  const std::int64_t period_ns = std::llround(1e9 * task.control_period_s);
  Outcome out;
  task::ArrivalTracker tracker(*task.task, task.control_period_s);
  loop::ControlCycle<Clock> cycle(*s.transport, *s.controller, *s.guard, first);
  rt::PeriodicTimer<Clock> timer(period_ns);
  loop::LoopOptions lo;
  lo.max_cycles = o.cycles > 0 ? o.cycles : std::llround(o.duration_s * o.rate_hz);
  lo.lost_timeout_ns = std::llround(o.lost_timeout_s * 1e9);
  lo.stop = &g_stop;
  out.arrivals.reserve(static_cast<std::size_t>(
      task::ArrivalTracker::count(*task.task, static_cast<double>(lo.max_cycles) * task.control_period_s)) + 16);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  out.stop = loop::run_control_loop(cycle, timer, stats, monitor, lo, [&](const loop::CycleRecord& r) noexcept {
    if (r.rx == loop::RxStatus::Fresh) {
      // Arrival at the end of each half cycle of the task clock: end-effector error from the measured joints.
      if (tracker.due(r.task_t)) {
        solver::Vector3 p;
        s.model->ee_position(cycle.measurement().x.q, p);
        const task::Arrival a = tracker.arrive(r.task_t, p);
        out.last_ee_error_mm = a.ee_error_mm;
        if (out.arrivals.size() < out.arrivals.capacity()) out.arrivals.push_back(a);
      }
    }
    if (r.commanded) {
      out.command_latency.record(r.latency_ns, r.cycle);
      out.command_ready.record(r.ready_ns, r.cycle);
    }
    if (ring != nullptr) ring->push(r);
  });
  out.cycle = cycle.counters();
  if (s.can != nullptr) s.can->finish();  // shutdown, brakes on
  loop::HealthCounts h;
  h.stop = out.stop;
  h.cycles = stats.cycles();
  h.deadline_misses = stats.missed_periods();
  h.commanding_interrupted = out.cycle.commanding_interrupted;
  h.guard_trips = s.guard->counters().trips;
  h.fallback_ticks = out.cycle.fallback_ticks;
  h.never_commanded = o.transport != "sim" && out.cycle.commanded == 0;
  h.robot_safety_stops = s.transport->counters().safety_stops;
  out.verdict = loop::judge(h, {o.max_deadline_miss_ratio});
  return out;
}

bool write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  f << text;
  return static_cast<bool>(f);
}

int report(const Options& o, const Setup& s, const Outcome& out, const rt::CycleStats& stats,
           const loop::LoopReport& lr, const rt::LogWriter<loop::CycleRecord>* log,
           const rt::SpscRing<loop::CycleRecord>& ring) {
  json j;
  to_json(j, lr);
  j.update(controller_section(s, o, out));
  rt::add_cycle_stats(j, stats);
  s.transport->report(j);
  if (j.contains("session")) j["session"]["commanding_interrupted"] = out.cycle.commanding_interrupted;
  j["guard"] = guard_section(*s.guard);
  if (log != nullptr) j["log"] = {{"file", o.log_path}, {"written", log->written()}, {"dropped", ring.drops()}};
  if (s.can_log) {
    s.can_log->stop();
    j["can"]["log"] = {{"file", o.can_log_path}, {"format", "candump -L"}, {"written", s.can_log->written()},
                       {"dropped", s.can_ring->drops()}};
  }
  std::string error;
  if (!o.histogram_path.empty() &&
      !rt::write_cyclictest_file(o.histogram_path, rt::to_cyclictest(stats.histogram(rt::Metric::Wakeup)), error)) {
    std::cerr << "iiwa-mpc: " << error << "\n";
    return 4;
  }
  if (!o.report_path.empty() && !write_text(o.report_path, j.dump(2) + "\n")) {
    std::cerr << "iiwa-mpc: cannot write " << o.report_path << "\n";
    return 4;
  }
  const auto& cs = j["compute_us"];
  std::cerr << "iiwa-mpc: " << loop::to_string(out.verdict.status) << " (" << loop::to_string(out.stop) << "): "
            << stats.cycles() << " cycles, "
            << stats.missed_periods() << " deadline misses, compute p50/p99/p99.9/max " << cs["p50"].get<double>()
            << "/" << cs["p99"].get<double>() << "/" << cs["p999"].get<double>() << "/" << cs["max"].get<double>()
            << " us, page faults " << lr.monitor->usage().minor_faults << "+" << lr.monitor->usage().major_faults
            << ", allocations " << lr.monitor->allocations() << ", guard trips " << s.guard->counters().trips
            << ", command latency p50/p99/max " << out.command_latency.percentile_us(0.5) << "/"
            << out.command_latency.percentile_us(0.99) << "/" << out.command_latency.percentile_us(1.0)
            << " us, budget cuts " << out.cycle.budget_cuts << "\n";
  for (const std::string& why : out.verdict.reasons) std::cerr << "iiwa-mpc:   " << why << "\n";
  return loop::exit_code(out.verdict.status);
}

int run(const Options& o) {
  Setup s;
  if (const int rc = build(o, s); rc != 0) return rc;
  const long long max_cycles = o.cycles > 0 ? o.cycles : std::llround(o.duration_s * o.rate_hz);
  rt::CycleStatsConfig sc;
  sc.sample_capacity = rt::recent_sample_capacity(max_cycles);
  rt::CycleStats stats(sc);
  rt::SpscRing<loop::CycleRecord> ring(1 << 14);
  rt::LogWriterOptions lopt;
  lopt.cpu = o.log_cpu;
  rt::LogWriter<loop::CycleRecord> log(ring, o.log_path, kLogHeader, format_record, lopt);
  const bool logging = !o.log_path.empty();
  std::string error;
  if (logging && !log.start(error)) {
    std::cerr << "iiwa-mpc: " << error << "\n";
    return 4;
  }
  rt::RtConfig rc;
  rt::parse_mode(o.rt_mode, rc.mode);
  rc.priority = o.priority;
  rc.cpu = o.cpu;
  rc.dma_latency = o.dma_latency;
  loop::LoopReport lr;
  lr.tool = "iiwa-mpc";
  lr.rate_hz = o.rate_hz;
  lr.rt = rt::setup_realtime_reporting(rc, "iiwa-mpc");
  if (lr.rt.must_abort()) return 3;
  loop::Measurement first;
  if (const int rc2 = connect(o, s, first); rc2 != 0) return rc2;
  loop::LoopMonitor monitor(o.warmup_cycles, &app::heap_allocations);
  Outcome out = o.pace == "none" ? run_loop<rt::UnpacedClock>(o, s, first, stats, monitor, logging ? &ring : nullptr)
                                 : run_loop<rt::MonotonicClock>(o, s, first, stats, monitor, logging ? &ring : nullptr);
  log.stop();
  lr.stop = out.stop;
  lr.verdict = out.verdict;
  lr.monitor = &monitor;
  return report(o, s, out, stats, lr, logging ? &log : nullptr, ring);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  const int last_cpu = rt::cpu_count() - 1;
  CLI::App app{
      "iiwa-mpc: 1 kHz full-dynamics MPC for the KUKA LBR iiwa 14 (FRI client, CAN FD drive bus or in-process\n"
      "simulation). Examples:\n"
      "  iiwa-mpc --transport fri --port 30200 --duration 10 --rt warn --report report.json\n"
      "  iiwa-mpc --transport can --can-if vcan0 --duration 10 --rt enforce --report r.json --can-log bus.log"};
  app.add_option("--transport", o.transport,
                 "fri: FRI client over UDP (the robot sends, we answer); can: master of the CiA 402 drive bus; "
                 "sim: in-process simulated arm")
      ->check(CLI::IsMember({"fri", "can", "sim"}))->capture_default_str();
  app.add_option("--can-if", o.can_if, "CAN: SocketCAN interface (CAN FD, MTU 72)")->capture_default_str();
  app.add_option("--can-log", o.can_log_path, "CAN: log every frame in candump -L format (a non-real-time thread)");
  app.add_option("--can-heartbeat-ms", o.can_heartbeat_ms, "CAN: the drives' heartbeat producer time (0x1017)")
      ->check(CLI::Range(1, 10000))->capture_default_str();
  app.add_option("--can-heartbeat-timeout-ms", o.can_heartbeat_timeout_ms,
                 "CAN: the master's heartbeat consumer time (default: the producer time + 10 periods)")
      ->check(CLI::Range(0.0, 1e6));
  app.add_option("--can-watchdog-cycles", o.can_watchdog_cycles, "CAN: periods without a command before a drive faults (0x2000)")
      ->check(CLI::Range(1, 100))->capture_default_str();
  app.add_option("--can-feedback-timeout", o.can_feedback_timeout,
                 "CAN: consecutive SYNCs without a drive's feedback before it is lost (every drive quick-stops)")
      ->check(CLI::Range(1, 1000))->capture_default_str();
  app.add_option("--can-rx-window", o.can_rx_window, "CAN: feedback is waited for until the deadline + this fraction of the period")
      ->check(CLI::Range(0.05, 0.95))->capture_default_str();
  app.add_option("--can-quick-stop-damping", o.can_quick_stop_damping, "CAN: the drives' damped stop D, N m s/rad (0x2001)")
      ->check(CLI::Range(0.0, 1000.0))->capture_default_str();
  app.add_option("--fri-version", o.fri_version, "FRI version of the robot's controller (message layout and framing)")
      ->check(CLI::IsMember({"1.15", "2.5", "2.7"}))->capture_default_str();
  app.add_flag("--fri-detect-framing", o.fri_detect_framing,
               "let the robot's first datagram decide bare (1.x/2.5) or framed (2.7) messages, and report it");
  app.add_option("--port", o.port, "UDP port to bind (FRI client port of the robot's configuration)")
      ->check(CLI::Range(1, 65535))->capture_default_str();
  app.add_option("--bind", o.bind, "local IPv4 address to bind")->capture_default_str();
  app.add_option("--controller", o.controller, "cl: closed-loop MPC; ol: open-loop MPC (+ joint PD); tsid: task-space inverse dynamics")
      ->check(CLI::IsMember({"cl", "ol", "tsid"}))->capture_default_str();
  app.add_option("--config", o.config, "task YAML (default: the built-in copy of robot/tasks/pick_place.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", o.sets, "override a config key, e.g. --set ocp.control_weight=1e-4 (repeatable)");
  app.add_option("--rate", o.rate_hz, "control rate in Hz (FRI: the robot's send rate; the period must not exceed "
                                      "the task's ocp.node_dt)")
      ->check(CLI::Range(10.0, 4000.0))->capture_default_str();
  app.add_option("--horizon", o.horizon, "OCP nodes N (overrides ocp.horizon)")->check(CLI::Range(1, 128));
  app.add_option("--iterations", o.iterations, "max FDDP iterations per tick (overrides mpc.iterations)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--iteration-cutoff-us", o.iteration_cutoff_us,
                 "the tick's compute budget from the measurement on, in us (default 60 % of the period): past it "
                 "the preparation is cut between nodes and the best available policy is used (budget_cuts)")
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
  app.add_option("--max-deadline-miss-ratio", o.max_deadline_miss_ratio,
                 "fraction of the periods an ok run may miss (above: status degraded)")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  app.add_option("--pace", o.pace,
                 "realtime: one cycle per period; none: cycles back to back (--transport sim only: soak tests; "
                 "wake-up and slack figures are then meaningless)")
      ->check(CLI::IsMember({"realtime", "none"}))->capture_default_str();
  app.add_option("--log-cpu", o.log_cpu, "CPU of the log thread, -1 = any")->check(CLI::Range(-1, last_cpu));
  app.add_option("--inject-fault", o.inject_faults,
                 "TEST HOOK, never on a robot: inject a fault inside the controller, KIND@START[+DURATION][:VALUE[:JOINT]] "
                 "with KIND nan (NaN command), stall (VALUE ms of compute), spike (VALUE rad on joint JOINT's "
                 "measurement), times in s of robot time; repeatable (loop/fault_injection.hpp)")
      ->group("Test hooks (fault injection)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  return run(o);
}
