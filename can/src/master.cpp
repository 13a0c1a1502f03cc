// The cyclic part of the bus master: SYNC, feedback, command, the fault reactions (master.hpp).
#include "can/master.hpp"

#include "can/bus_budget.hpp"
#include <algorithm>
#include <cmath>
#include <ctime>

namespace can {

const char* to_string(MasterStop s) noexcept {
  static constexpr const char* kNames[] = {"none",           "emcy",    "drive_fault", "feedback_timeout", "heartbeat_timeout",
                                           "drive_rebooted", "enable_refused", "bus_off", "send_error"};
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

const char* to_string(Layout l) noexcept {
  switch (l) {
    case Layout::Shared: return "shared";
    case Layout::PerNode: return "per_node";
    case Layout::Cia402: return "cia402";
  }
  return "unknown";
}

namespace {
std::int64_t realtime_ns() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}
}  // namespace

Master::Master(const MasterConfig& c, Port& port)
    : cfg_(c), port_(port), n_(std::clamp(c.drives, 0, kMaxDrives)), period_ns_(std::llround(c.period_s * 1e9)) {
  for (int n = 1; n <= n_; ++n) view(n).lsb = torque_lsb(cfg_.rated_torque_nm[static_cast<std::size_t>(n - 1)]);
}

const char* Master::state_name() const noexcept {
  static constexpr const char* kNames[] = {"idle", "starting", "enabling", "operational", "stopped", "finished"};
  const auto i = static_cast<std::size_t>(phase_);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

bool Master::may_command() const noexcept {
  if (phase_ != Phase::Enabling && phase_ != Phase::Operational) return false;
  for (int n = 1; n <= n_; ++n)
    if (drive(n).state != State402::SwitchedOn && drive(n).state != State402::OperationEnabled) return false;
  return true;
}

void Master::log(const Frame& f) noexcept {
  if (cfg_.log != nullptr) cfg_.log->push(LoggedFrame{f});
}

bool Master::transmit(Frame f) noexcept {
  f.t_ns = realtime_ns();
  if (port_.send(f) != PortStatus::Ok) {
    ++c_.send_errors;
    return false;
  }
  ++c_.frames_sent;
  if (phase_ == Phase::Enabling || phase_ == Phase::Operational || phase_ == Phase::Stopped)
    c_.loop_bus_time_s += frame_time_s(f);
  if (fdf_on_rx_ && f.fd) f.flags |= kFlagFdf;
  log(f);
  return true;
}

void Master::dispatch(const Frame& f, std::int64_t now) noexcept {
  log(f);
  if (f.error) {
    ++c_.error_frames;
    if ((f.id & kErrCrtl) != 0 && (f.data[1] & (kErrCrtlRxPassive | kErrCrtlTxPassive)) != 0) ++c_.error_passive;
    if ((f.id & kErrBusOff) != 0) {
      ++c_.bus_off;
      quick_stop_all(MasterStop::BusOff, 0, f.id, now);
    }
    return;
  }
  ++c_.frames_received;
  if (f.fd && (f.flags & kFlagFdf) != 0) fdf_on_rx_ = true;
  if (phase_ == Phase::Enabling || phase_ == Phase::Operational || phase_ == Phase::Stopped)
    c_.loop_bus_time_s += frame_time_s(f);
  if (f.eff || f.rtr) {
    ++c_.unknown_id;
    return;
  }
  const std::uint32_t id = f.id;
  // Which function, which node (the predefined connection set: function code in bits 10..7).
  std::uint32_t base = 0;
  if (id > kIdTpdo1Base && id <= kIdTpdo1Base + 0x7F) base = kIdTpdo1Base;
  else if (cfg_.layout == Layout::Cia402 && id > kIdTpdo2Base && id <= kIdTpdo2Base + 0x7F) base = kIdTpdo2Base;
  else if (id > kIdEmcyBase && id <= kIdEmcyBase + 0x7F) base = kIdEmcyBase;
  else if (id > kIdHeartbeatBase && id <= kIdHeartbeatBase + 0x7F) base = kIdHeartbeatBase;
  else if (id > kIdSdoTxBase && id <= kIdSdoTxBase + 0x7F) base = kIdSdoTxBase;
  if (base == 0) {
    if (id == kIdSync || id == kIdNmt || id == kIdCommand || (id > 0x200 && id <= 0x27F)) ++c_.foreign;  // a master's frames
    else ++c_.unknown_id;
    return;
  }
  const int node = static_cast<int>(id - base);
  if (base == kIdHeartbeatBase && f.len == kHeartbeatLen) heard_[static_cast<std::size_t>(node)] = true;
  if (!valid_node(node, n_)) {
    ++c_.unknown_node;  // not a node of this robot's bus (start-up refuses its heartbeat or boot-up)
    return;
  }
  view(node).last_frame_ns = now;
  if (base == kIdTpdo1Base && cfg_.layout == Layout::Cia402) on_cia402_feedback(node, 0, f);
  else if (base == kIdTpdo2Base) on_cia402_feedback(node, 1, f);
  else if (base == kIdTpdo1Base) on_feedback(node, f, now);
  else if (base == kIdEmcyBase) on_emcy(node, f, now);
  else if (base == kIdHeartbeatBase) on_heartbeat(node, f, now);
  else if (f.len != kSdoLen) ++c_.malformed;
  else if (sdo_waiting_ && node == sdo_node_) {
    sdo_answer_ = decode_sdo(f);
    sdo_done_ = true;
  } else {
    ++c_.foreign;  // an SDO answer nobody asked for
  }
}

void Master::on_feedback(int node, const Frame& f, std::int64_t now) noexcept {
  if (!f.fd || f.len != kFeedbackLen) {
    ++c_.malformed;
    return;
  }
  DriveView& d = view(node);
  const FeedbackPdo p = decode_feedback(f);
  take_state(d, p.statusword);
  d.flags = p.flags;
  if (collecting_ && p.sync_counter == counter_) {
    if (got_[static_cast<std::size_t>(node - 1)]) {
      ++c_.malformed;  // a second answer to one SYNC
      return;
    }
    got_[static_cast<std::size_t>(node - 1)] = true;
    ++c_.feedback_received;
    d.q = counts_to_rad(p.position);
    d.v = raw_to_velocity(p.velocity);
    d.tau = raw_to_torque(p.torque, d.lsb);
    d.missing_in_a_row = 0;
  } else {
    // After its window: late, not lost (the drive is alive). It answers the last missing SYNC: the
    // newest state there is, one SYNC old (the next measurement extrapolates it by one period).
    ++c_.late;
    ++d.late;
    if (d.pending_counter != 0 && p.sync_counter == d.pending_counter) {
      --c_.lost;
      --d.lost;
      d.pending_counter = 0;
      d.q = counts_to_rad(p.position);
      d.v = raw_to_velocity(p.velocity);
      d.tau = raw_to_torque(p.torque, d.lsb);
      d.missing_in_a_row = 1;
    }
  }
  (void)now;
}

void Master::take_state(DriveView& d, std::uint16_t statusword) noexcept {
  const State402 s = decode_state(statusword);
  if ((s == State402::Fault || s == State402::FaultReactionActive) && d.state != State402::Fault &&
      d.state != State402::FaultReactionActive)
    ++d.faults;
  d.state = s;
}

// The CiA 402 layout's two TPDOs (part 0: statusword + position, 1: velocity + torque). Without a SYNC
// counter a frame belongs to the SYNC whose window it arrives in; after the window it is late.
void Master::on_cia402_feedback(int node, int part, const Frame& f) noexcept {
  if (f.len != kCia402FeedbackLen) {
    ++c_.malformed;
    return;
  }
  DriveView& d = view(node);
  const auto j = static_cast<std::size_t>(node - 1);
  if (part == 0) take_state(d, get_u16(f.data));
  if (!collecting_) {
    ++c_.late;
    ++d.late;
    return;
  }
  const std::uint8_t bit = static_cast<std::uint8_t>(1u << part);
  if ((parts_[j] & bit) != 0) {
    ++c_.malformed;  // a second answer to one SYNC
    return;
  }
  parts_[j] = static_cast<std::uint8_t>(parts_[j] | bit);
  if (part == 0) d.q = counts_to_rad(static_cast<std::int32_t>(get_u32(f.data + 2)));
  if (part == 1) {
    d.v = static_cast<std::int32_t>(get_u32(f.data)) * kVelocityLsb;
    d.tau = raw_to_torque(static_cast<std::int16_t>(get_u16(f.data + 4)), d.lsb);
  }
  if (parts_[j] == 3) {
    got_[j] = true;
    ++c_.feedback_received;
    d.missing_in_a_row = 0;
  }
}

void Master::on_emcy(int node, const Frame& f, std::int64_t now) noexcept {
  if (f.len != kEmcyLen) {
    ++c_.malformed;
    return;
  }
  const Emcy e = decode_emcy(f);
  DriveView& d = view(node);
  ++c_.emcy_received;
  ++d.emcy;
  d.last_emcy_code = e.code;
  d.last_emcy_register = e.error_register;
  d.last_emcy_t = t_of(now);
  if (e.code != kEmcyNoError && (phase_ == Phase::Enabling || phase_ == Phase::Operational))
    quick_stop_all(MasterStop::Emcy, node, e.code, now);
}

void Master::on_heartbeat(int node, const Frame& f, std::int64_t now) noexcept {
  if (f.len != kHeartbeatLen || !valid_nmt_state(f.data[0])) {
    ++c_.malformed;
    return;
  }
  DriveView& d = view(node);
  ++c_.heartbeats_received;
  d.nmt = static_cast<NmtState>(f.data[0]);
  d.have_heartbeat = true;
  d.last_heartbeat_ns = now;
  if (d.nmt == NmtState::BootUp) d.booted = true;
  if (d.nmt == NmtState::BootUp && (phase_ == Phase::Enabling || phase_ == Phase::Operational))
    quick_stop_all(MasterStop::DriveRebooted, node, 0, now);
}

void Master::drain(std::int64_t now) noexcept {
  Frame f;
  for (int i = 0; i < kMaxDrainFrames; ++i) {
    const PortStatus s = port_.receive(f);
    if (s != PortStatus::Ok) break;
    dispatch(f, now);
  }
}

bool Master::send_sync(std::int64_t now) noexcept {
  counter_ = next_sync_counter(counter_);
  got_.fill(false);
  parts_.fill(0);
  sync_ns_ = now;
  collecting_ = true;
  ++c_.sync_sent;
  return transmit(encode_sync(counter_));
}

void Master::collect(std::int64_t until_ns) noexcept {
  for (;;) {
    drain(port_.now_ns());
    bool all = true;
    for (int n = 1; n <= n_; ++n) all = all && got_[static_cast<std::size_t>(n - 1)];
    if (all) break;
    if (port_.now_ns() >= until_ns) break;
    port_.wait(until_ns);
  }
  collecting_ = false;
}

bool Master::send_command(const JointTorques* tau, bool quick_stop) noexcept {
  CommandPdo c;
  c.sync_counter = counter_;
  for (int n = 1; n <= n_; ++n) {
    DriveView& d = view(n);
    CommandSlot& s = c.slot[n - 1];
    if (quick_stop) {
      s.controlword = kCwQuickStop;
      s.target_torque = 0;
      continue;
    }
    switch (d.state) {
      case State402::SwitchOnDisabled: s.controlword = kCwShutdown; break;
      case State402::ReadyToSwitchOn: s.controlword = kCwSwitchOn; break;
      case State402::SwitchedOn:
      case State402::OperationEnabled: s.controlword = tau != nullptr ? kCwEnableOperation : kCwSwitchOn; break;
      default: s.controlword = kCwShutdown; break;
    }
    if (tau != nullptr) {
      const double t = (*tau)[static_cast<std::size_t>(n - 1)];
      s.target_torque = torque_to_raw(t, d.lsb);
      if (s.target_torque != kInvalidTorque && s.target_torque > -32767 && s.target_torque < 32767)
        d.max_quantisation_nm = std::fmax(d.max_quantisation_nm, std::fabs(t - s.target_torque * d.lsb));
    }
  }
  return transmit_command(c);
}

bool Master::transmit_command(const CommandPdo& c) noexcept {
  ++c_.commands_sent;
  if (cfg_.layout == Layout::Shared) return transmit(encode_command(c, n_));
  bool ok = true;
  for (int n = 1; n <= n_; ++n)
    ok = transmit(cfg_.layout == Layout::PerNode ? encode_node_command(n, c.sync_counter, c.slot[n - 1])
                                                   : encode_cia402_command(n, c.slot[n - 1])) && ok;
  return ok;
}

void Master::quick_stop_all(MasterStop reason, int node, std::uint32_t detail, std::int64_t now) noexcept {
  if (phase_ == Phase::Stopped) return;
  stop_.reason = reason;
  stop_.node = node;
  stop_.cycle = c_.cycles;
  stop_.t = t_of(now);
  stop_.detail = detail;
  if (valid_node(node, n_)) stop_.since_last_frame_ms = 1e-6 * static_cast<double>(now - view(node).last_frame_ns);
  phase_ = Phase::Stopped;  // receive() sends every drive the quick stop in this cycle and every later one
}

void Master::check_health(std::int64_t now) noexcept {
  const std::int64_t hb_timeout = std::llround(cfg_.heartbeat_timeout_ms * 1e6);
  for (int n = 1; n <= n_ && phase_ != Phase::Stopped; ++n) {
    DriveView& d = view(n);
    if (d.state == State402::Fault || d.state == State402::FaultReactionActive)
      quick_stop_all(MasterStop::DriveFault, n, static_cast<std::uint32_t>(d.state), now);
    else if (d.missing_in_a_row >= static_cast<std::uint64_t>(cfg_.feedback_timeout_cycles))
      quick_stop_all(MasterStop::FeedbackTimeout, n, static_cast<std::uint32_t>(d.missing_in_a_row), now);
    else if (now - d.last_heartbeat_ns > hb_timeout)
      quick_stop_all(MasterStop::HeartbeatTimeout, n, static_cast<std::uint32_t>((now - d.last_heartbeat_ns) / 1'000'000), now);
    else if (d.state == State402::QuickStopActive || d.state == State402::SwitchOnDisabled)
      quick_stop_all(MasterStop::DriveFault, n, static_cast<std::uint32_t>(d.state), now);  // it left the enabled states
    else if (d.enable_cycles > static_cast<std::uint64_t>(cfg_.enable_timeout_cycles))
      quick_stop_all(MasterStop::EnableRefused, n, static_cast<std::uint32_t>(d.state), now);
  }
}

CycleStatus Master::receive(std::int64_t deadline_ns, BusState& m) noexcept {
  if (phase_ == Phase::Idle || phase_ == Phase::Starting) return CycleStatus::Lost;
  const std::int64_t now = port_.now_ns();
  drain(now);
  ++c_.cycles;
  if (!send_sync(now) && phase_ != Phase::Stopped) quick_stop_all(MasterStop::SendError, 0, 0, now);
  const std::int64_t window = std::llround(cfg_.rx_window * static_cast<double>(period_ns_));
  collect((deadline_ns > 0 ? deadline_ns : now) + window);
  const std::int64_t after = port_.now_ns();
  bool all = true;
  for (int n = 1; n <= n_; ++n) {
    if (got_[static_cast<std::size_t>(n - 1)]) continue;
    all = false;
    DriveView& d = view(n);
    ++c_.lost;
    ++d.lost;
    ++d.missing_in_a_row;
    d.pending_counter = counter_;
  }
  if (!all) ++c_.cycles_without_feedback;
  if (phase_ != Phase::Stopped) check_health(after);
  if (phase_ == Phase::Stopped) {
    send_command(nullptr, true);
    return CycleStatus::Lost;
  }
  if (!all) ++c_.extrapolated;
  fill(m);
  return CycleStatus::Fresh;
}

void Master::fill(BusState& m) const noexcept {
  m.t = t_of(sync_ns_);
  const double dt = 1e-9 * static_cast<double>(period_ns_);
  for (int n = 1; n <= n_; ++n) {
    const DriveView& d = drives_[static_cast<std::size_t>(n - 1)];
    const bool have = got_[static_cast<std::size_t>(n - 1)];
    // A missing answer (at most feedback_timeout_cycles - 1 in a row): the position extrapolated.
    m.q[static_cast<std::size_t>(n - 1)] = have ? d.q : d.q + d.v * dt * static_cast<double>(d.missing_in_a_row);
    m.v[static_cast<std::size_t>(n - 1)] = d.v;
    m.tau[static_cast<std::size_t>(n - 1)] = d.tau;
  }
}

bool Master::send(const JointTorques& tau_wire) noexcept {
  if (phase_ != Phase::Enabling && phase_ != Phase::Operational) return false;
  bool all_enabled = true;
  for (int n = 1; n <= n_; ++n) {
    DriveView& d = view(n);
    const bool enabled = d.state == State402::OperationEnabled;
    all_enabled = all_enabled && enabled;
    d.enable_cycles = enabled ? 0 : d.enable_cycles + 1;
  }
  if (all_enabled) phase_ = Phase::Operational;
  if (!send_command(&tau_wire, false)) {
    quick_stop_all(MasterStop::SendError, 0, 0, port_.now_ns());
    return false;
  }
  return true;
}

void Master::stop() noexcept {
  if (phase_ != Phase::Enabling && phase_ != Phase::Operational) return;
  const std::int64_t window = std::llround(cfg_.rx_window * static_cast<double>(period_ns_));
  std::int64_t next = port_.now_ns();
  for (int k = 0; k < 2; ++k) {
    pump_until(next);
    send_sync(port_.now_ns());
    collect(next + window);
    CommandPdo c;
    c.sync_counter = counter_;
    for (CommandSlot& s : c.slot) s = {kCwShutdown, 0};
    transmit_command(c);
    next += period_ns_;
  }
  pump_until(next);
  transmit(encode_nmt(NmtCommand::EnterPreOperational, 0));
  phase_ = Phase::Finished;
}

}  // namespace can
