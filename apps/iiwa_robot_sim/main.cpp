// iiwa-robot-sim: the robot side of an FRI connection as a separate process, in the KUKA
// controller's role. The simulated iiwa (sim/: true dynamics at 10 kHz RK4, gravity compensation
// inside the robot, effort saturation) runs in its own SCHED_FIFO loop; every send period it
//   1. reads the client's answers (non-blocking) into the session (fri::RobotSession validates the
//      sender, the reflected sequence counter, the commanded joint position and finiteness);
//   2. picks the torque: the latest valid torque command in COMMANDING_ACTIVE, otherwise the damped
//      hold -D v (plus its own gravity compensation) — never an old torque after a timeout;
//   3. sends the monitoring message (measured joint position and torque, commanded torque, IPO joint
//      position, session state, quality, time stamp) to the client address it was given;
//   4. integrates the arm over the period with that torque.
// The session walks IDLE -> MONITORING_WAIT -> MONITORING_READY -> COMMANDING_WAIT -> COMMANDING_ACTIVE
// and drops to MONITORING_WAIT (safe hold) when commands stop for --timeout-cycles or the quality
// degrades; with --rearm (default) it requests commanding again once the link is good, so a client
// that restarts takes over again. It keeps sending monitoring messages until a client answers.
// Safety (--safety enforce, the default; sim/safety_monitor.hpp): as KUKA's controller, the robot stops
// the arm when a joint leaves its position or velocity limit or a commanded torque exceeds the joint's
// limit: braking (a strong damped stop), then drives off with the brakes closed; the FRI session leaves
// COMMANDING_ACTIVE at once, robot info reports SAFETY_STOP_LEVEL_1 (drives OFF once braked), and the
// session is not commanded again in this run (a real stop must be acknowledged). The report names the
// joint, the limit, the value and the time; --safety observe only counts the would-be stops.
// Every torque command decoded from the client is checked against the joints' limits as sent
// (unguarded_torques_received), and every safe hold is logged with its reason and the cycles / ms the
// client had been silent (the robot's time to safe).
//
// Exit codes: 0 ok, 2 bad options, 3 real-time set-up failed in enforce mode, 4 socket/output error.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <fri/robot_session.hpp>
#include <fri/udp.hpp>
#include <iiwa14/dynamics.hpp>
#include <iostream>
#include <loop/report.hpp>
#include <loop/sim_transport.hpp>
#include <nlohmann/json.hpp>
#include <rt/clock.hpp>
#include <rt/cycle_stats.hpp>
#include <rt/periodic.hpp>
#include <rt/report_json.hpp>
#include <rt/setup.hpp>
#include <safety/damped_hold.hpp>
#include <shell/heap_count.hpp>
#include <shell/options.hpp>
#include <shell/periodic_loop.hpp>
#include <shell/parse.hpp>
#include <shell/program_task.hpp>
#include <shell/report_file.hpp>
#include <shell/stop_signal.hpp>
#include <sim/robot_sim.hpp>

namespace {

using nlohmann::json;
using shell::ExitCode;

struct Options {
  std::string client;  // HOST:PORT
  int bind_port = 0;
  std::string config;
  std::vector<std::string> sets;
  double rate_hz = 1000;
  shell::RunLength length;  // default: until interrupted
  shell::RealtimeOptions rt;
  int timeout_cycles = 5;
  int quality_window = 100;
  bool rearm = true;
  double hold_damping = 5.0;
  std::vector<double> push;  // start, duration, fx, fy, fz
  double position_noise = 0.0;
  double encoder_resolution = 0.0;
  long long seed = 1;
  std::string report_path;
  std::string fri_version = "1.15";
  std::string command_mode = "torque";
  std::vector<std::string> io;  // NAME:TYPE:DIRECTION[=VALUE]
  std::string safety = "enforce";
  double braking_damping = 50.0;
};

// The robot's own joint position controller in JOINT_POSITION mode (the KUKA controller servos to
// the client's position; gravity is compensated on top): tau = Kp (q_cmd - q) - Kd v, N m / rad.
const iiwa14::VectorQ kServoKp = (iiwa14::VectorQ() << 800, 800, 500, 500, 200, 100, 60).finished();
const iiwa14::VectorQ kServoKd = (iiwa14::VectorQ() << 40, 40, 25, 25, 10, 5, 3).finished();

// --io NAME:TYPE:DIRECTION[=VALUE]: TYPE bool|digital|analog, DIRECTION in|out. false + why on error.
bool parse_io(const std::string& spec, fri::IoValue& out, std::string& why) {
  const auto c1 = spec.find(':'), c2 = spec.find(':', c1 == std::string::npos ? c1 : c1 + 1);
  if (c1 == std::string::npos || c2 == std::string::npos) return why = "expected NAME:TYPE:DIRECTION[=VALUE]", false;
  const auto eq = spec.find('=', c2);
  const std::string name = spec.substr(0, c1), type = spec.substr(c1 + 1, c2 - c1 - 1);
  const std::string dir = spec.substr(c2 + 1, eq == std::string::npos ? std::string::npos : eq - c2 - 1);
  const std::string value = eq == std::string::npos ? "0" : spec.substr(eq + 1);
  if (name.empty() || name.size() > fri::kMaxNameLength) return why = "the name must have 1 to 63 bytes", false;
  if (dir != "in" && dir != "out") return why = "DIRECTION must be in or out", false;
  const fri::IoDirection d = dir == "in" ? fri::IoDirection::Input : fri::IoDirection::Output;
  std::uint64_t digital = 0;
  double analog = 0.0;
  if (type == "bool" && (value == "0" || value == "1")) out = fri::IoValue::boolean(name, d, value == "1");
  else if (type == "digital" && shell::parse_unsigned(value, digital)) out = fri::IoValue::digital_value(name, d, digital);
  else if (type == "analog" && shell::parse_number(value, analog)) out = fri::IoValue::analog_value(name, d, analog);
  else if (type == "bool" || type == "digital" || type == "analog") return why = "bad value '" + value + "'", false;
  else return why = "TYPE must be bool (value 0/1), digital or analog", false;
  return true;
}

// The FRI session's configuration from the options.
ExitCode session_config(const Options& o, fri::RobotSessionConfig& rc) {
  fri::parse_version(o.fri_version, rc.version);  // checked by the option parser
  const long long rate = std::llround(o.rate_hz);  // a whole-ms period (kFriSendRate)
  rc.send_period_ms = static_cast<std::uint32_t>(1000 / rate);
  rc.late_reply_ns = 800'000'000LL / rate;
  rc.timeout_cycles = static_cast<std::uint32_t>(o.timeout_cycles);
  rc.quality_window = static_cast<std::uint32_t>(o.quality_window);
  const bool position = o.command_mode == "position";
  rc.command_mode = position ? fri::ClientCommandMode::JointPosition : fri::ClientCommandMode::Torque;
  rc.robot_info.control_mode = position ? fri::ControlMode::Position : fri::ControlMode::JointImpedance;
  rc.robot_info.has_control_mode = true;
  for (const std::string& spec : o.io) {
    fri::IoValue v;
    std::string why;
    if (!parse_io(spec, v, why) || !rc.io.add(v)) {
      std::cerr << "iiwa-robot-sim: --io '" << spec << "': " << (why.empty() ? "at most 10 IO values" : why) << "\n";
      return ExitCode::BadUsage;
    }
  }
  return ExitCode::Ok;
}

bool parse_client(const std::string& text, fri::Peer& client) {
  std::string host, why;
  std::uint16_t port = 0;
  if (shell::parse_ipv4_endpoint(text, host, port, why) && fri::Peer::parse(host.c_str(), port, client)) return true;
  std::cerr << "iiwa-robot-sim: --client '" << text << "': " << why << "\n";
  return false;
}

// The simulated arm from the task and the command line.
ExitCode make_robot(const Options& o, std::unique_ptr<sim::RobotSim>& robot) {
  shell::ProgramTask pt;
  if (!shell::load_task(o.config, o.sets, "iiwa-robot-sim", pt)) return ExitCode::BadUsage;
  shell::SimTask& st = pt.sim;
  st.config.control_dt = 1.0 / o.rate_hz;  // the send period
  st.config.hold_damping = o.hold_damping;
  // The plant's delay is the measured-to-applied latency; the FRI exchange below already has one cycle of
  // it (the torque of cycle k answers the measurement of cycle k - 1), so the arm adds the rest.
  st.config.command_delay_ticks = std::max(0, st.config.command_delay_ticks - 1);
  if (o.position_noise > 0) st.config.position_noise = o.position_noise;
  if (o.encoder_resolution > 0) st.config.encoder_resolution = o.encoder_resolution;
  st.config.seed = static_cast<std::uint64_t>(o.seed);
  sim::parse_safety_mode(o.safety, st.config.safety.mode);  // checked by the option parser
  st.config.safety.braking_damping = o.braking_damping;
  if (!o.push.empty()) {
    if (o.push.size() != 5 || o.push[0] < 0 || o.push[1] < 0) {
      std::cerr << "iiwa-robot-sim: --push expects START,DURATION,FX,FY,FZ (s, s, N) with START, DURATION >= 0\n";
      return ExitCode::BadUsage;
    }
    st.has_push = true;
    st.push = {o.push[0], o.push[1], Eigen::Vector3d(o.push[2], o.push[3], o.push[4])};
  }
  try {
    robot = std::make_unique<sim::RobotSim>(st.config);
  } catch (const std::exception& e) {
    std::cerr << "iiwa-robot-sim: " << e.what() << "\n";
    return ExitCode::BadUsage;
  }
  if (st.has_push) robot->set_push(st.push);
  robot->reset(pt.task.initial.q, pt.task.initial.v);
  return ExitCode::Ok;
}

// Every entry into the safe hold (bounded, filled in the loop without allocating): when, why, and how
// long the client had been silent then (COMMANDING_ACTIVE cycles without a complete command; ms since
// the last cycle that had one): the robot's time to safe after the controller stopped.
struct SafeHold {
  long long cycle;
  double t;
  const char* reason;  // timeout, quality_drop, safety_stop, stop
  std::uint32_t silent_cycles;
  double since_last_command_ms;
};
struct SafeHoldLog {
  static constexpr std::size_t kCapacity = 256;
  std::array<SafeHold, kCapacity> entries{};
  std::size_t count = 0, dropped = 0;
  void add(const SafeHold& h) noexcept {
    if (count < kCapacity) entries[count++] = h;
    else ++dropped;
  }
};

// The robot's side of one FRI cycle and what it counts.
struct RobotLoop {
  const Options& o;
  sim::RobotSim& robot;
  fri::UdpSocket& sock;
  fri::RobotSession& session;
  const fri::Peer& client;
  std::int64_t late_reply_ns;
  fri::Version session_version;
  fri::ClientCommandMode command_mode;
  std::array<std::uint8_t, fri::kMaxDatagramSize + 64> rx{};
  std::array<std::uint8_t, fri::kMaxDatagramSize> tx{};
  fri::MonitoringData msg{};
  iiwa14::VectorQ tau = iiwa14::VectorQ::Zero();
  std::uint64_t truncated = 0;
  long long send_errors = 0, sim_faults = 0, active_cycles = 0, hold_cycles = 0;
  std::uint64_t torque_commands = 0, unguarded = 0;  // decoded from the client; beyond a joint's limit
  SafeHoldLog holds{};
  std::int64_t last_complete_ns = 0;  // send time of the last cycle closed with a complete command
  long long cycle_index = 0;

  // Datagrams already queued when the socket is read at/after the reply deadline arrived before it:
  // they are judged at min(now, by_ns), not at the (possibly late) wake-up of this read.
  void drain(std::int64_t by_ns) noexcept {
    const std::int64_t now = std::min(rt::monotonic_ns(), by_ns);
    sock.drain(rx, truncated, [&](std::span<const std::uint8_t> bytes, const fri::Peer& from) {
      session.on_command(bytes, from, now);
      check_torque(session.last_decoded());
    });
  }

  // Every torque the client sent, as sent (gravity excluded): finite and within the joint's limit.
  void check_torque(const fri::CommandData* c) noexcept {
    if (c == nullptr || !c->has_torque) return;
    ++torque_commands;
    for (std::size_t j = 0; j < fri::kNumJoints; ++j)
      if (!(std::fabs(c->joint_torque[j]) <= iiwa14::kEffortLimit[j])) {
        ++unguarded;
        return;
      }
  }

  // The session left COMMANDING_ACTIVE (or not) at this cycle boundary: log the safe hold.
  void note_transition(fri::SessionState before, const fri::RobotCounters& c0, std::int64_t now_ns) noexcept {
    const fri::RobotCounters& c = session.counters();
    if (session.state() == fri::SessionState::CommandingActive && session.silent_cycles() == 0) last_complete_ns = now_ns;
    if (before != fri::SessionState::CommandingActive || session.state() == fri::SessionState::CommandingActive) return;
    const char* why = c.safety_stops > c0.safety_stops   ? "safety_stop"
                      : c.timeouts > c0.timeouts         ? "timeout"
                      : c.quality_drops > c0.quality_drops ? "quality_drop"
                                                           : "stop";
    holds.add({cycle_index, robot.time(), why, session.silent_cycles(), 1e-6 * static_cast<double>(now_ns - last_complete_ns)});
  }

  // After the arm's step: a stop of the robot's safety controller ends the FRI session's commanding.
  void apply_safety(std::int64_t now_ns) noexcept {
    if (!robot.safety_stopped()) return;
    if (!session.safety_stopped()) {
      const fri::SessionState before = session.state();
      const fri::RobotCounters c0 = session.counters();
      session.safety_stop(fri::SafetyState::SafetyStopLevel1);
      note_transition(before, c0, now_ns);
    }
    if (robot.safety().brakes_closed() && session.robot_info().drive_state[0] != fri::DriveState::Off) {
      fri::RobotInfo info = session.robot_info();
      info.drive_state_count = fri::kNumJoints;
      info.drive_state.fill(fri::DriveState::Off);  // braked: drives off, brakes closed
      session.set_robot_info(info);
    }
  }

  // The torque: the latest valid torque command in COMMANDING_ACTIVE (TORQUE mode), the servo to the
  // latest position command (JOINT_POSITION mode), else the damped hold (never an old torque); then
  // the monitoring message of this cycle (ipo position: the servo's setpoint, else the measurement).
  void measure(const sim::Measurement& m) noexcept {
    const fri::JointArray* pos = session.position_command();
    if (const fri::JointArray* cmd = session.torque_command()) {
      for (int j = 0; j < iiwa14::kNq; ++j) tau(j) = (*cmd)[static_cast<std::size_t>(j)];
      ++active_cycles;
    } else if (pos != nullptr) {
      for (int j = 0; j < iiwa14::kNq; ++j)
        tau(j) = kServoKp(j) * ((*pos)[static_cast<std::size_t>(j)] - m.q(j)) - kServoKd(j) * m.v(j);
      ++active_cycles;
    } else {
      safety::damped_hold(m.v, o.hold_damping, tau);
      ++hold_cycles;
    }
    for (std::size_t j = 0; j < static_cast<std::size_t>(iiwa14::kNq); ++j) {
      msg.measured_joint_position[j] = m.q(static_cast<int>(j));
      msg.measured_torque[j] = m.tau_motor(static_cast<int>(j));
      msg.commanded_torque[j] = tau(static_cast<int>(j));
      msg.ipo_joint_position[j] = pos != nullptr ? (*pos)[j] : m.q(static_cast<int>(j));
    }
    msg.has_commanded_torque = true;
    msg.has_ipo_joint_position = true;
    msg.has_timestamp = true;
    msg.timestamp_sec = static_cast<std::uint32_t>(m.t);
    msg.timestamp_nanosec = static_cast<std::uint32_t>((m.t - std::floor(m.t)) * 1e9);
  }

  void cycle(const rt::WakeResult& w, rt::CycleMeter& meter, rt::CycleStats& stats) noexcept {
    meter.begin(w);
    drain(INT64_MAX);  // answers that came after the reply deadline of the last cycle (they count as late)
    if (o.rearm && session.state() == fri::SessionState::MonitoringReady) session.request_commanding(true);
    meter.compute_begin();
    measure(robot.measurement());
    meter.compute_end();
    std::size_t len = 0;
    const std::int64_t send_ns = rt::monotonic_ns();
    const fri::SessionState before = session.state();
    const fri::RobotCounters c0 = session.counters();
    if (session.build_monitoring(msg, send_ns, tx, len) == fri::EncodeStatus::Ok &&
        sock.send_to(std::span<const std::uint8_t>(tx.data(), len), client) != fri::SocketStatus::Ok)
      ++send_errors;
    note_transition(before, c0, send_ns);
    meter.compute_begin();
    if (robot.step(tau) == sim::SimStatus::NonFinite) ++sim_faults;
    apply_safety(send_ns);
    ++cycle_index;
    meter.compute_end();
    stats.record(meter.end());
    // The answer to this cycle's message is due within late_reply_ns of sending it: read the socket at
    // that point of the cycle (absolute deadline), so a timely answer is seen as timely.
    const std::int64_t reply_check_ns = send_ns + late_reply_ns - 20'000;
    rt::sleep_until_monotonic_ns(reply_check_ns);
    drain(reply_check_ns);
  }
};

json malformed_by_reason(const fri::RobotCounters& c) {
  json j = json::object();
  for (std::size_t r = 1; r < fri::kNumDecodeStatus; ++r)
    if (c.malformed_by_reason[r] > 0) j[fri::to_string(static_cast<fri::DecodeStatus>(r))] = c.malformed_by_reason[r];
  return j;
}

json safe_holds(const RobotLoop& l) {
  json a = json::array();
  for (std::size_t i = 0; i < l.holds.count; ++i) {
    const SafeHold& h = l.holds.entries[i];
    a.push_back({{"cycle", h.cycle}, {"t", h.t}, {"reason", h.reason}, {"silent_cycles", h.silent_cycles},
                 {"since_last_command_ms", h.since_last_command_ms}});
  }
  return a;
}

json robot_section(const RobotLoop& l) {
  const fri::RobotCounters& c = l.session.counters();
  iiwa14::Placement ee;
  iiwa14::ee_placement(l.robot.q(), ee);
  return {{"client", std::string(l.client.to_string().data())},
          {"plant", shell::plant_report(l.robot.config(), 0.0)},
          {"commands_received", c.commands_received},  // every valid answer (with or without torque)
          {"cycles_applying_torque_command", l.active_cycles},
          {"timeouts", c.timeouts},
          {"safe_hold_entered", c.safe_hold_entered},
          {"active_cycles", l.active_cycles},
          {"hold_cycles", l.hold_cycles},
          {"fri_version", fri::to_string(l.session_version)},
          {"client_command_mode", fri::to_string(l.command_mode)},
          {"rejected", {{"malformed", c.malformed + l.truncated}, {"foreign", c.foreign}, {"duplicate", c.duplicate},
                        {"sequence", c.rejected_sequence}, {"position", c.rejected_position}, {"mode", c.rejected_mode},
                        {"io", c.rejected_io}, {"incomplete", c.incomplete}}},
          {"malformed_by_reason", malformed_by_reason(c)},
          {"io_writes_applied", c.io_writes_applied},
          {"bad_cycles", c.bad_cycles},
          {"quality_drops", c.quality_drops},
          {"final_state", fri::to_string(l.session.state())},
          {"final_quality", fri::to_string(l.session.quality())},
          {"send_errors", l.send_errors},
          {"sim_faults", l.sim_faults},
          {"torque_commands_received", l.torque_commands},
          {"unguarded_torques_received", l.unguarded},
          {"unguarded_definition", "torque commands decoded from the client with a joint torque (as sent, gravity "
                                   "excluded) beyond that joint's URDF effort limit (non-finite ones do not decode: "
                                   "malformed_by_reason.NonFinite)"},
          {"safe_holds", safe_holds(l)},
          {"safety_stops", c.safety_stops},
          {"safety_state", fri::to_string(l.session.robot_info().safety_state)},
          {"safety", loop::safety_report(l.robot.safety(), l.robot.config().control_dt)},
          {"ee_position", {ee.translation.x(), ee.translation.y(), ee.translation.z()}}};
}

void print_summary(const RobotLoop& l, const rt::CycleStats& stats) {
  const fri::RobotCounters& c = l.session.counters();
  std::cerr << "iiwa-robot-sim: " << stats.cycles() << " cycles, " << c.commands_received << " commands, "
            << c.timeouts << " timeouts, safe hold entered " << c.safe_hold_entered << " times, safety stops "
            << c.safety_stops << ", final state " << fri::to_string(l.session.state()) << "\n";
  const sim::SafetyCounters& sc = l.robot.safety().counters();
  const sim::SafetyEvent& e = sc.stops > 0 ? sc.stop : sc.first;
  if (e.kind == sim::LimitKind::None) return;
  std::cerr << "iiwa-robot-sim: " << (sc.stops > 0 ? "SAFETY STOP" : "limit violated (observe mode, not stopped)")
            << " at t = " << e.t << " s: " << iiwa14::kJointNames[static_cast<std::size_t>(e.joint)] << " "
            << sim::to_string(e.kind) << " " << e.value << " beyond its limit " << e.limit
            << (sc.stops > 0 ? " (braked, session out of COMMANDING_ACTIVE, not commanded again)" : "") << "; "
            << sc.episodes << " violation(s) in the run\n";
}

ExitCode report(const Options& o, const RobotLoop& l, const rt::CycleStats& stats, const loop::LoopReport& lr) {
  json j;
  to_json(j, lr);
  rt::add_cycle_stats(j, stats);
  j.update(robot_section(l));
  if (shell::write_report("iiwa-robot-sim", o.report_path, j) != ExitCode::Ok) return ExitCode::IoError;
  print_summary(l, stats);
  return ExitCode::Ok;
}

// The robot's loop: one FRI cycle per send period until the run length or a stop signal.
loop::StopReason run_loop(const Options& o, RobotLoop& l, rt::CycleStats& stats, loop::LoopMonitor& monitor) {
  rt::CycleMeter meter;
  l.session.start();
  return shell::run_periodic(o.rate_hz, o.length.max_cycles(o.rate_hz), monitor,
                             [&](rt::PeriodicTimer<>& timer) noexcept { l.cycle(timer.wait_next(), meter, stats); });
}

ExitCode run(const Options& o) {
  fri::Peer client;
  if (!parse_client(o.client, client)) return ExitCode::BadUsage;
  std::unique_ptr<sim::RobotSim> robot;
  if (const ExitCode rc = make_robot(o, robot); rc != ExitCode::Ok) return rc;
  fri::UdpSocket sock;
  if (!sock.open("0.0.0.0", static_cast<std::uint16_t>(o.bind_port))) {
    std::cerr << "iiwa-robot-sim: cannot bind UDP port " << o.bind_port << ": " << std::strerror(sock.last_error()) << "\n";
    return ExitCode::IoError;
  }
  fri::RobotSessionConfig rc;
  if (const ExitCode bad = session_config(o, rc); bad != ExitCode::Ok) return bad;
  fri::RobotSession session(client, rc);
  rt::CycleStatsConfig scfg;
  scfg.sample_capacity = rt::recent_sample_capacity(o.length.max_cycles(o.rate_hz));
  rt::CycleStats stats(scfg);
  loop::LoopReport lr = shell::start_realtime("iiwa-robot-sim", o.rate_hz, o.rt);
  if (lr.rt.must_abort()) return ExitCode::RealtimeSetup;
  std::cerr << "iiwa-robot-sim: sending monitoring messages to " << client.to_string().data() << " every "
            << 1000.0 / o.rate_hz << " ms\n";
  RobotLoop l{o, *robot, sock, session, client, rc.late_reply_ns, rc.version, rc.command_mode};
  loop::LoopMonitor monitor(o.rt.warmup_cycles, &shell::heap_allocations);
  lr.stop = run_loop(o, l, stats, monitor);
  lr.monitor = &monitor;
  return report(o, l, stats, lr);
}

void add_session_options(CLI::App& app, Options& o) {
  app.add_option("--client", o.client, "the FRI client's IPv4:PORT (where monitoring messages go)")->required();
  app.add_option("--fri-version", o.fri_version, "FRI version this controller speaks (message layout and framing)")
      ->check(CLI::IsMember({"1.15", "2.5", "2.7"}))->capture_default_str();
  app.add_option("--command-mode", o.command_mode,
                 "client command mode of the FRI session: torque (joint torques added to the robot's gravity "
                 "compensation) or position (the robot servos to the client's joint positions)")
      ->check(CLI::IsMember({"torque", "position"}))->capture_default_str();
  app.add_option("--io", o.io, "an IO value of the FRI session, NAME:TYPE:DIRECTION[=VALUE], TYPE bool|digital|analog, "
                               "DIRECTION in|out (repeatable, at most 10)");
  app.add_option("--bind-port", o.bind_port, "local UDP port to send from / receive on (0 = any)")
      ->check(CLI::Range(0, 65535))->capture_default_str();
  // KUKA's FRI send period is a whole number of ms (1 to 100).
  shell::add_rate_option(app, o.rate_hz, "send rate: a whole-ms send period, 1000 (1 ms) down to 10 (100 ms)")
      ->check(shell::kFriSendRate);
  app.add_option("--timeout-cycles", o.timeout_cycles, "cycles without a torque command before the safe hold")
      ->check(CLI::Range(1, 10000))->capture_default_str();
  app.add_option("--quality-window", o.quality_window,
                 "cycles over which the connection quality is judged (bad = no timely valid answer)")
      ->check(CLI::Range(1, static_cast<int>(fri::kMaxQualityWindow)))->capture_default_str();
  app.add_flag("!--no-rearm", o.rearm, "do not request commanding again after a drop");
}

void add_arm_options(CLI::App& app, Options& o) {
  app.add_option("--config", o.config, "task YAML for the initial state and the sim section (default: built-in)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", o.sets, "override a config key (repeatable)");
  shell::add_plant_option(app, o.sets);
  app.add_option("--hold-damping", o.hold_damping, "damped hold -D v, D in Nm s/rad")
      ->check(CLI::Range(0.0, 1000.0))->capture_default_str();
  app.add_option("--safety", o.safety,
                 "the robot's limits (URDF position, velocity, commanded torque): enforce (a violation is a safety stop: "
                 "braking, session out of COMMANDING_ACTIVE), observe (counted and reported only), off")
      ->check(CLI::IsMember({"enforce", "observe", "off"}))->capture_default_str();
  app.add_option("--braking-damping", o.braking_damping, "the safety stop's braking torque -D v, D in Nm s/rad")
      ->check(CLI::Range(1.0, 1000.0))->capture_default_str();
  app.add_option("--push", o.push, "end-effector push START,DURATION,FX,FY,FZ (s, s, N)")->delimiter(',')->expected(5);
  app.add_option("--position-noise", o.position_noise, "measured joint position noise (rad, std dev)")
      ->check(CLI::Range(0.0, 0.1));
  app.add_option("--encoder-resolution", o.encoder_resolution, "joint position quantisation step (rad)")
      ->check(CLI::Range(0.0, 0.1));
  app.add_option("--seed", o.seed, "noise seed")->check(CLI::Range(0LL, 1LL << 62))->capture_default_str();
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{
      "iiwa-robot-sim: the simulated iiwa 14 behind FRI, in the KUKA controller's role (sends monitoring\n"
      "messages, applies torque commands, falls back to a damped hold). Example:\n"
      "  iiwa-robot-sim --client 127.0.0.1:30200 --duration 10 --report robot.json"};
  add_session_options(app, o);
  add_arm_options(app, o);
  shell::add_run_length(app, o.length);
  shell::add_realtime_options(app, o.rt);
  shell::add_report_option(app, o.report_path);
  if (const auto rc = shell::parse_command_line(app, argc, argv)) return shell::code(*rc);
  return shell::code(run(o));
}
