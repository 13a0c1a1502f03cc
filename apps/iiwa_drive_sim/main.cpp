// iiwa-drive-sim: the arm behind the drive bus, as a separate process. One drive firmware instance per
// joint of --robot (robots/registry.hpp; the iiwa 14 by default: firmware/, node IDs 1-N, each with its own
// SocketCAN socket on --can-if, as N MCUs with N CAN controllers; its rated torque 0x6076 the joint's URDF
// effort limit) around the simulated arm's true dynamics (sim/drive_plant.hpp: no gravity compensation on
// this bus, the joints' holding brakes). The plant runs every arm the solver is compiled for (six and seven
// joints: iiwa14, panda, ur5; the joint count chosen once at start-up); a robot without a model is refused
// naming why, though --print-budget prints its bus. Every period (--rate) of its SCHED_FIFO loop:
//   1. between the periods: every frame as it arrives (ppoll on the N sockets), handled by its
//      drive at once (SYNC -> the feedback TPDO; the command PDO -> torque target; SDO; NMT);
//   2. at the period: each drive's control tick (velocity, watchdog, stop, torque, heartbeat), the
//      injected faults that are due, one integration step of the arm with the motors' torques.
// Faults (--fault, repeatable, the fault grammar of shell/fault_spec.hpp; start in s after all N
// drives first reached OPERATION_ENABLED, i.e. the controller's loop runs): silent,node=N,start=T (drive
// N stops transmitting), emcy,node=N,start=T (drive N raises an over-temperature fault, EMCY 0x4310),
// startup-fault,node=N (drive N is in a fault a reset cannot clear). The report (--report) has per
// drive its state, watchdog trips, commands received and every other counter, and the time of its first
// stop. --print-budget prints the bus-load table of the robot's N drives.
//
// Exit codes: 0 ok, 2 bad options, 3 real-time set-up failed in enforce mode, 4 CAN or output error.
#include <poll.h>

#include <can/bus_budget.hpp>
#include <can/socketcan.hpp>
#include <cmath>
#include <cstdio>
#include <firmware/drive.hpp>
#include <firmware/linux_hal.hpp>
#include <iostream>
#include <loop/report.hpp>
#include <memory>
#include <nlohmann/json.hpp>
#include <rt/clock.hpp>
#include <rt/cycle_stats.hpp>
#include <rt/periodic.hpp>
#include <rt/report_json.hpp>
#include <robots/registry.hpp>
#include <rt/setup.hpp>
#include <sim/drive_plant.hpp>

#include <shell/fault_spec.hpp>
#include <shell/heap_count.hpp>
#include <shell/options.hpp>
#include <shell/periodic_loop.hpp>
#include <shell/program_task.hpp>
#include <shell/report_file.hpp>
#include <shell/stop_signal.hpp>
#include <shell/task_options.hpp>

namespace {

using nlohmann::json;
using shell::ExitCode;
constexpr int kMaxDrives = can::kMaxDrives;

struct Options {
  std::string robot = "iiwa14";
  std::string can_if;
  std::string config;
  std::vector<std::string> sets;
  double rate_hz = 1000.0;
  shell::RunLength length;  // default: until interrupted
  shell::RealtimeOptions rt;
  std::vector<double> push;
  double position_noise = 0.0;
  long long seed = 1;
  std::vector<std::string> faults;
  int heartbeat_ms = 100;
  bool fixed_mapping = false;
  std::string report_path;
  bool print_budget = false;
};

enum class FaultKind { Silent, Emcy, StartupFault };
constexpr const char* kFaultNames[] = {"silent", "emcy", "startup-fault"};
struct DriveFault {
  FaultKind kind = FaultKind::Silent;
  int node = 0;
  double t = 0.0;       // after enabling (the option)
  double at = -1.0;     // when it happened (s since the start)
  bool done = false;
  const char* name() const { return kFaultNames[static_cast<int>(kind)]; }
};

// silent,node=N,start=T | emcy,node=N,start=T | startup-fault,node=N (N 1..drives); false + error naming the key.
bool parse_fault(const std::string& text, int drives, DriveFault& f, std::string& error) {
  shell::FaultSpec s;
  int kind = 0;
  if (!shell::FaultSpec::parse(text, kFaultNames, s, kind, error)) return false;
  f.kind = static_cast<FaultKind>(kind);
  long long node = 0;
  if (!s.required_integer("node", 1, drives, node, error)) return false;
  f.node = static_cast<int>(node);
  if (f.kind != FaultKind::StartupFault && !s.required_number("start", 0.0, 1e7, f.t, error)) return false;
  return s.finish(error);
}

// The bus-load table of a bus of `drives` nodes (the robot's joints) at 1 kHz.
void print_budget(const robots::Robot& robot) {
  using namespace can;
  const double period = 1e-3;
  const int n = robot.dof;
  std::printf("%s: %d drives (nodes 1-%d)\n\n", robot.name.c_str(), n, n);
  std::printf("| frame | bytes | per 1 ms | bits nominal + data (worst-case stuffing) | us each | us per period |\n");
  std::printf("|---|---|---|---|---|---|\n");
  auto row = [](const CycleFrame& f) {
    const FrameBits b = f.fd ? fd_frame_bits(f.len) : classic_frame_bits(f.len);
    const double us = 1e6 * frame_time_s(b);
    std::printf("| %s | %d | %d | %d + %d | %.2f | %.2f |\n", f.name, f.len, f.per_cycle, b.nominal, b.data, us,
                us * f.per_cycle);
  };
  for (const CycleFrame& f : cycle_frames(n)) row(f);
  std::printf("| **total at %.0f / %.0f Mbit/s** | | | | | **%.1f (%.1f %% of the period, limit %.0f %%)** |\n",
              kBusRates.nominal_bps / 1e6, kBusRates.data_bps / 1e6, 1e6 * cycle_bus_time_s(n),
              100 * cycle_bus_load(period, n), 100 * kMaxBusLoad);
  row(kEmcyFrame);
  std::printf("| a period with one EMCY | | | | | %.1f (%.1f %%) |\n", 1e6 * cycle_bus_load_with_emcy(period, n) * period,
              100 * cycle_bus_load_with_emcy(period, n));
  for (double d : {2e6, 5e6})
    std::printf("| same frames at 1 / %.0f Mbit/s | | | | | %.1f (%.1f %%) |\n", d / 1e6, 1e6 * cycle_bus_time_s(n, {1e6, d}),
                100 * cycle_bus_load(period, n, {1e6, d}));
  for (const LayoutBudget& l : layouts(n))
    std::printf("| layout %s | | | | | %.1f (%.1f %%; within %.0f %% up to %.0f Hz) |\n", l.name, 1e6 * layout_bus_time_s(l),
                100 * layout_bus_time_s(l) / period, 100 * kMaxBusLoad, layout_max_rate_hz(l));
  std::printf("| classic CAN 1 Mbit/s (8-byte frames: SYNC, %d feedback, %d command, heartbeat, EMCY) | | | | | %.1f (%.1f %%) |\n",
              2 * n, classic_command_frames(n), 1e6 * classic_cycle_bus_time_s(1e6, n),
              100 * classic_cycle_bus_time_s(1e6, n) / period);
}

template <int N>
using Plant = sim::generic::DrivePlant<N>;

// The robot's drives on their sockets, what happened to each drive (the arm behind them: a Plant<N>).
struct Bench {
  const robots::Robot* robot = nullptr;
  int count = 0;  // the drives: the robot's joints, nodes 1..count
  std::array<can::SocketCanPort, kMaxDrives> ports;
  firmware::LinuxClock clock;
  std::vector<std::unique_ptr<firmware::Drive>> drives;
  std::vector<DriveFault> faults;
  std::array<can::State402, kMaxDrives> last_state{};
  std::array<double, kMaxDrives> first_stop_t{};  // first entry into QUICK_STOP_ACTIVE / FAULT_REACTION_ACTIVE
  std::array<const char*, kMaxDrives> first_stop_state{};
  std::array<int, kMaxDrives> state_changes{};
  double t0 = 0.0;
  double enabled_t = -1.0;  // all drives OPERATION_ENABLED for the first time
  long long sim_faults = 0;
};

template <int N>
ExitCode make_drives(const Options& o, Bench& b, Plant<N>& plant);

// The robot whose drives are simulated: one with a model (a plant of its joint count); nullptr after a
// message naming why otherwise.
const robots::Robot* drive_robot(const Options& o) {
  const robots::Robot* r = robots::find(o.robot);  // --robot is checked against the registry's names
  if (r == nullptr) return nullptr;
  if (r->has_model() && r->dof <= kMaxDrives) return r;
  std::cerr << "iiwa-drive-sim: --robot " << r->name << ": its bus carries " << r->dof << " drives (nodes 1-" << r->dof
            << "; --print-budget prints its bus load), but it has no " << r->dof
            << "-joint model: the simulated arm behind the drives (sim::DrivePlant) is built for the solver's joint "
               "counts (solver/types.hpp SOLVER_JOINT_COUNTS)\n";
  return nullptr;
}

template <int N>
ExitCode make_bench(const Options& o, const robots::Robot& robot, Bench& b, std::unique_ptr<Plant<N>>& plant) {
  b.robot = &robot;
  b.count = b.robot->dof;
  shell::generic::ProgramTask<N> pt;
  if (!shell::load_task(o.config, o.sets, "iiwa-drive-sim", pt, b.robot->name)) return ExitCode::BadUsage;
  pt.sim.config.control_dt = 1.0 / o.rate_hz;
  pt.sim.config.seed = static_cast<std::uint64_t>(o.seed);
  if (o.position_noise > 0) pt.sim.config.position_noise = o.position_noise;
  for (const std::string& s : o.faults) {
    DriveFault f;
    std::string error;
    if (!parse_fault(s, b.count, f, error)) {
      std::cerr << "iiwa-drive-sim: --fault: " << error << " (silent,node=N,start=T; emcy,node=N,start=T; "
                << "startup-fault,node=N; N 1.." << b.count << " for " << b.robot->name << ", T >= 0 s)\n";
      return ExitCode::BadUsage;
    }
    b.faults.push_back(f);
  }
  try {
    plant = std::make_unique<Plant<N>>(pt.sim.config, pt.task.initial.q);
  } catch (const std::exception& e) {
    std::cerr << "iiwa-drive-sim: " << e.what() << "\n";
    return ExitCode::BadUsage;
  }
  if (!o.push.empty()) {
    if (o.push.size() != 5 || o.push[0] < 0 || o.push[1] < 0) {
      std::cerr << "iiwa-drive-sim: --push expects START,DURATION,FX,FY,FZ (s, s, N) with START, DURATION >= 0\n";
      return ExitCode::BadUsage;
    }
    plant->arm().set_push({o.push[0], o.push[1], Eigen::Vector3d(o.push[2], o.push[3], o.push[4])});
  }
  return make_drives(o, b, *plant);
}

// The robot's drives, each on its own socket with its node's receive filters, its rated torque the joint's
// effort limit.
template <int N>
ExitCode make_drives(const Options& o, Bench& b, Plant<N>& plant) {
  for (int j = 0; j < b.count; ++j) {
    const int node = j + 1;
    can::Filter f[firmware::kDriveFilterCount];
    firmware::drive_filters(node, f);
    if (!b.ports[static_cast<std::size_t>(j)].open(o.can_if.c_str(), f, firmware::kDriveFilterCount, false)) {
      std::cerr << "iiwa-drive-sim: drive " << node << ": " << b.ports[static_cast<std::size_t>(j)].error() << "\n";
      return ExitCode::IoError;
    }
    firmware::DriveConfig dc;
    dc.node = static_cast<std::uint8_t>(node);
    dc.rated_torque_nm = b.robot->arm<N>().limits.effort[static_cast<std::size_t>(j)];
    dc.cycle_period_us = static_cast<std::uint32_t>(std::lround(1e6 / o.rate_hz));
    dc.heartbeat_ms = static_cast<std::uint16_t>(o.heartbeat_ms);
    dc.fixed_mapping = o.fixed_mapping;
    b.drives.push_back(std::make_unique<firmware::Drive>(
        dc, firmware::Hal{b.ports[static_cast<std::size_t>(j)], b.clock, plant.motors()[static_cast<std::size_t>(j)]}));
  }
  return ExitCode::Ok;
}

void start_drives(Bench& b) {
  b.t0 = 1e-9 * static_cast<double>(rt::monotonic_ns());
  for (int j = 0; j < b.count; ++j) {
    firmware::Drive& d = *b.drives[static_cast<std::size_t>(j)];
    d.start();
    for (const DriveFault& f : b.faults)
      if (f.kind == FaultKind::StartupFault && f.node == j + 1)
        d.raise_fault(can::kEmcyDriveTemperature, can::kErrRegTemperature, true);
    b.last_state[static_cast<std::size_t>(j)] = d.state();
    b.first_stop_t[static_cast<std::size_t>(j)] = -1.0;
  }
}

double now_s(const Bench& b) { return 1e-9 * static_cast<double>(rt::monotonic_ns()) - b.t0; }

void note_states(Bench& b) noexcept {
  for (int j = 0; j < b.count; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const can::State402 s = b.drives[i]->state();
    if (s == b.last_state[i]) continue;
    ++b.state_changes[i];
    if ((s == can::State402::QuickStopActive || s == can::State402::FaultReactionActive) && b.first_stop_t[i] < 0) {
      b.first_stop_t[i] = now_s(b);
      b.first_stop_state[i] = can::to_string(s);
    }
    b.last_state[i] = s;
  }
  if (b.enabled_t < 0) {
    bool all = true;
    for (const auto& d : b.drives) all = all && d->state() == can::State402::OperationEnabled;
    if (all) b.enabled_t = now_s(b);
  }
}

// Until the deadline: every frame as it arrives, handled by its drive.
void serve_frames(Bench& b, std::int64_t until_ns) noexcept {
  pollfd fds[kMaxDrives];
  for (int j = 0; j < b.count; ++j) fds[j] = {b.ports[static_cast<std::size_t>(j)].fd(), POLLIN, 0};
  for (;;) {
    const std::int64_t left = until_ns - rt::monotonic_ns();
    if (left <= 0) break;
    timespec ts{left / 1'000'000'000, left % 1'000'000'000};
    const int r = ::ppoll(fds, static_cast<nfds_t>(b.count), &ts, nullptr);
    if (r <= 0) {
      if (r < 0 && errno != EINTR) break;
      if (r == 0) break;
      continue;
    }
    for (int j = 0; j < b.count; ++j)
      if ((fds[j].revents & POLLIN) != 0) b.drives[static_cast<std::size_t>(j)]->process_frames();
    note_states(b);
  }
}

void inject_due_faults(Bench& b, double t) noexcept {
  for (DriveFault& f : b.faults) {
    if (f.done || f.kind == FaultKind::StartupFault || b.enabled_t < 0 || t - b.enabled_t < f.t) continue;
    firmware::Drive& d = *b.drives[static_cast<std::size_t>(f.node - 1)];
    if (f.kind == FaultKind::Silent) d.set_silent(true);
    else d.raise_fault(can::kEmcyDriveTemperature, can::kErrRegTemperature, false);
    f.done = true;
    f.at = t;
  }
}

json drives_section(const Bench& b, double period_s) {
  json a = json::array();
  for (int j = 0; j < b.count; ++j) {
    const auto i = static_cast<std::size_t>(j);
    const firmware::Drive& d = *b.drives[i];
    const firmware::DriveCounters& c = d.counters();
    const firmware::WatchdogEvent& w = d.last_watchdog();
    char code[8];
    std::snprintf(code, sizeof code, "0x%04X", d.error_code());
    a.push_back({{"joint", b.robot->joint_names[i]},
                 {"node", j + 1},
                 {"state", can::to_string(d.state())},
                 {"nmt", can::to_string(d.nmt_state())},
                 {"watchdog_trips", c.watchdog_trips},
                 {"watchdog_since_command_cycles",
                  c.watchdog_trips > 0 ? json(1e-6 * w.since_command_us / period_s) : json(nullptr)},
                 {"commands_received", c.commands},
                 {"syncs_received", c.syncs},
                 {"feedback_sent", c.tpdo_sent},
                 {"heartbeats_sent", c.heartbeats_sent},
                 {"emcy_sent", c.emcy_sent},
                 {"malformed", c.malformed},
                 {"late_commands", c.late_commands},
                 {"invalid_commands", c.invalid_commands},
                 {"clamped_commands", c.clamped_commands},
                 {"slew_limited", c.slew_limited},
                 {"quick_stops", c.quick_stops},
                 {"faults", c.faults},
                 {"fault_resets", c.fault_resets},
                 {"sdo_requests", c.sdo_requests},
                 {"sdo_aborts", c.sdo_aborts},
                 {"nmt_commands", c.nmt_commands},
                 {"tx_errors", c.tx_errors},
                 {"error_code", code},
                 {"state_changes", b.state_changes[i]},
                 {"first_stop", b.first_stop_t[i] < 0 ? json(nullptr)
                                                       : json{{"t", b.first_stop_t[i]}, {"state", b.first_stop_state[i]}}}});
  }
  return a;
}

template <int N>
ExitCode report(const Options& o, const Bench& b, const Plant<N>& plant, const rt::CycleStats& stats,
                const loop::LoopReport& lr) {
  json j;
  to_json(j, lr);
  rt::add_cycle_stats(j, stats);
  j["interface"] = o.can_if;
  j["drives"] = drives_section(b, 1.0 / o.rate_hz);
  json faults = json::array();
  for (const DriveFault& f : b.faults)
    faults.push_back({{"kind", f.name()}, {"node", f.node}, {"joint", b.robot->joint_names[static_cast<std::size_t>(f.node - 1)]},
                      {"after_enabled_s", f.t}, {"at", f.kind == FaultKind::StartupFault ? json(0.0) : (f.done ? json(f.at) : json(nullptr))}});
  j["faults"] = faults;
  j["enabled_at"] = b.enabled_t < 0 ? json(nullptr) : json(b.enabled_t);
  j["period_s"] = 1.0 / o.rate_hz;
  j["plant"] = shell::plant_report(plant.arm().config(), 0.0);
  j["sim_faults"] = b.sim_faults;
  const auto& q = plant.arm().q();
  j["robot"] = b.robot->name;
  j["final_q"] = std::vector<double>(q.data(), q.data() + b.count);
  if (shell::write_report("iiwa-drive-sim", o.report_path, j) != ExitCode::Ok) return ExitCode::IoError;
  std::cerr << "iiwa-drive-sim: " << stats.cycles() << " cycles; drive states:";
  for (const auto& d : b.drives) std::cerr << " " << can::to_string(d->state());
  std::cerr << "\n";
  return ExitCode::Ok;
}

// Every period: the frames as they arrive until the deadline, then the drives' ticks, the faults that are
// due and one step of the arm.
template <int N>
loop::StopReason run_loop(const Options& o, Bench& b, Plant<N>& plant, rt::CycleStats& stats, loop::LoopMonitor& monitor) {
  rt::CycleMeter meter;
  return shell::run_periodic(o.rate_hz, o.length.max_cycles(o.rate_hz), monitor, [&](rt::PeriodicTimer<>& timer) noexcept {
    serve_frames(b, timer.next_deadline_ns());
    meter.begin(timer.wait_next());
    meter.compute_begin();
    inject_due_faults(b, now_s(b));
    for (auto& d : b.drives) d->poll();
    note_states(b);
    if (plant.step() == sim::SimStatus::NonFinite) ++b.sim_faults;
    meter.compute_end();
    stats.record(meter.end());
  });
}

template <int N>
ExitCode run(const Options& o, const robots::Robot& robot) {
  Bench b;
  std::unique_ptr<Plant<N>> plant;
  if (const ExitCode rc = make_bench(o, robot, b, plant); rc != ExitCode::Ok) return rc;
  rt::CycleStatsConfig scfg;
  scfg.sample_capacity = rt::recent_sample_capacity(o.length.max_cycles(o.rate_hz));
  rt::CycleStats stats(scfg);
  loop::LoopReport lr = shell::start_realtime("iiwa-drive-sim", o.rate_hz, o.rt);
  if (lr.rt.must_abort()) return ExitCode::RealtimeSetup;
  start_drives(b);
  std::cerr << "iiwa-drive-sim: " << b.count << " drives of " << b.robot->name << " (nodes 1-" << b.count << ") on "
            << o.can_if << ", " << o.rate_hz << " Hz\n";
  loop::LoopMonitor monitor(o.rt.warmup_cycles, &shell::heap_allocations);
  lr.stop = run_loop(o, b, *plant, stats, monitor);
  lr.monitor = &monitor;
  return report(o, b, *plant, stats, lr);
}

// The run for the robot's joint count (chosen once here); the robot has a model (drive_robot).
ExitCode run_robot(const Options& o, const robots::Robot& r) {
#define DRIVE_SIM_RUN(n) \
  if (r.dof == n) return run<n>(o, r);
  SOLVER_JOINT_COUNTS(DRIVE_SIM_RUN)
#undef DRIVE_SIM_RUN
  return ExitCode::BadUsage;
}

void add_options(CLI::App& app, Options& o) {
  shell::add_robot_option(app, o.robot);
  app.add_option("--can-if", o.can_if, "SocketCAN interface (CAN FD capable: MTU 72), e.g. vcan0");
  app.add_option("--config", o.config, "task YAML for the initial state and the sim section (default: built-in)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", o.sets, "override a config key (repeatable)");
  shell::add_plant_option(app, o.sets);
  shell::add_rate_option(app, o.rate_hz, "the drives' control tick and the arm's integration step");
  shell::add_run_length(app, o.length);
  shell::add_realtime_options(app, o.rt);
  app.add_option("--push", o.push, "end-effector push START,DURATION,FX,FY,FZ (s, s, N)")->delimiter(',')->expected(5);
  app.add_option("--noise", o.position_noise, "joint position noise before the encoders (rad, std dev)")
      ->check(CLI::Range(0.0, 0.1));
  app.add_option("--seed", o.seed, "noise seed")->check(CLI::Range(0LL, 1LL << 62))->capture_default_str();
  app.add_option("--fault", o.faults,
                 "inject a fault: silent,node=N,start=T; emcy,node=N,start=T; startup-fault,node=N (repeatable; T in s "
                 "after all drives were first enabled)");
  app.add_option("--heartbeat-ms", o.heartbeat_ms, "the drives' default heartbeat producer time (the master sets its own)")
      ->check(CLI::Range(0, 65535))->capture_default_str();
  shell::add_report_option(app, o.report_path);
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "iiwa-drive-sim: an arm (--robot; the iiwa 14 by default) behind a CAN FD bus of its CiA 402 drives (node IDs\n"
      "1-N, one per joint), for\n"
      "iiwa-mpc --transport can. Example:\n"
      "  iiwa-drive-sim --can-if vcan0 --duration 10 --report drives.json"};
  app.add_flag("--fixed-mapping", o.fixed_mapping,
               "a drive variant that offers only its default PDO mappings (0x1600 / 0x1A00 read-only)");
  auto* budget = app.add_flag("--print-budget", o.print_budget, "print the bus-load budget table (markdown) and exit");
  add_options(app, o);
  if (const auto rc = shell::parse_command_line(app, argc, argv)) return shell::code(*rc);
  if (budget->count() > 0) {
    print_budget(*robots::find(o.robot));  // --robot is checked against the registry's names
    return shell::code(ExitCode::Ok);
  }
  const robots::Robot* robot = drive_robot(o);
  if (robot == nullptr) return shell::code(ExitCode::BadUsage);
  if (o.can_if.empty()) {
    std::cerr << "iiwa-drive-sim: --can-if is required (e.g. --can-if vcan0)\n";
    return shell::code(ExitCode::BadUsage);
  }
  return shell::code(run_robot(o, *robot));
}
