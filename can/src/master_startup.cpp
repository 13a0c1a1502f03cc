// The bus master's start-up (master.hpp): heartbeats, NMT, the SDO configuration with read-back,
// fault reset, NMT start, the CiA 402 shutdown / switch on sequence. Before the loop: allocates, blocks.
#include "can/bus_budget.hpp"
#include "can/pdo_layout.hpp"
#include <cmath>
#include <cstdio>

#include "can/master.hpp"

namespace can {

namespace {
std::string hex(std::uint32_t v, int digits) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%0*X", digits, v);
  return b;
}
std::string object_text(ObjectId o) { return hex(o.index, 4) + ":" + hex(o.sub, 2).substr(2); }
}  // namespace

bool check_config(const MasterConfig& c, std::string& error) {
  const std::string bus = "the drive bus of " + c.robot + " (" + std::to_string(c.drives) + " drives)";
  if (c.drives < 1 || c.drives > kMaxDrives) {
    error = bus + ": the node count must be 1.." + std::to_string(kMaxDrives) + " (the master's capacity, kMaxDrives)";
    return false;
  }
  if (c.layout == Layout::Shared && !shared_layout_holds(c.drives)) {
    error = bus + ": the shared command frame on 0x200 cannot hold " + std::to_string(c.drives) + " drives' slots (" +
            std::to_string(command_mapped_len(c.drives)) + " bytes of CAN FD's " + std::to_string(kMaxFdLen) + ", " +
            std::to_string(shared_command_entries(c.drives)) + " mapping entries of a PDO's " + std::to_string(kMaxPdoEntries) +
            "): it holds at most " + std::to_string(kMaxSharedDrives) + "; use the per_node layout";
    return false;
  }
  for (int n = 1; n <= c.drives; ++n) {
    const auto j = static_cast<std::size_t>(n - 1);
    if (c.joint_names[j].empty()) {
      error = bus + ": node " + std::to_string(n) + " has no joint name";
      return false;
    }
    if (!(std::isfinite(c.rated_torque_nm[j]) && c.rated_torque_nm[j] > 0.0)) {
      error = bus + ": joint " + c.joint_names[j] + " (node " + std::to_string(n) + "): rated torque " +
              std::to_string(c.rated_torque_nm[j]) + " N m must be finite and positive (the URDF's effort limit)";
      return false;
    }
  }
  return true;
}

std::string Master::joint(int node) const {
  return std::string("joint ") + cfg_.joint_names[static_cast<std::size_t>(node - 1)] + " (node " +
         std::to_string(node) + ")";
}

void Master::pump_until(std::int64_t until_ns) noexcept {
  for (;;) {
    drain(port_.now_ns());
    if (port_.now_ns() >= until_ns) return;
    port_.wait(until_ns);
  }
}

bool Master::wait_for_all(bool DriveView::*flag, std::int64_t limit_ns, std::int64_t poll_ns) {
  for (;;) {
    bool all = true;
    for (int n = 1; n <= n_; ++n) all = all && drive(n).*flag;
    if (all) return true;
    if (port_.now_ns() >= limit_ns) return false;
    pump_until(std::min(limit_ns, port_.now_ns() + poll_ns));
  }
}

std::string Master::drives_without(bool DriveView::*flag) const {
  std::string names;
  for (int n = 1; n <= n_; ++n)
    if (!(drives_[static_cast<std::size_t>(n - 1)].*flag)) names.append(" ").append(joint(n));
  return names;
}

bool Master::wait_heartbeats(double timeout_s, std::string& error) {
  const std::int64_t start = port_.now_ns();
  const std::int64_t limit = timeout_s < 0 ? INT64_MAX : start + std::llround(timeout_s * 1e9);
  if (wait_for_all(&DriveView::have_heartbeat, limit, 10'000'000)) return true;
  error = "no heartbeat within " + std::to_string(timeout_s) + " s on " + cfg_.interface + " from" +
          drives_without(&DriveView::have_heartbeat);
  const std::string heard = nodes_heard();
  if (heard.empty())
    error += " (is iiwa-drive-sim running on " + cfg_.interface + "?)";
  else
    error += "; heard" + heard + ": the bus must carry " + std::to_string(n_) + " drives, nodes 1-" + std::to_string(n_) +
             ", one per joint of " + cfg_.robot + " (drives for another robot? iiwa-drive-sim --robot " + cfg_.robot + ")";
  return false;
}

// " nodes 1-6 9" of every node whose heartbeat or boot-up came; empty: none.
std::string Master::nodes_heard() const {
  std::string s;
  int count = 0;
  for (int n = 1; n < static_cast<int>(heard_.size()); ++n) {
    if (!heard_[static_cast<std::size_t>(n)]) continue;
    int last = n;
    while (last + 1 < static_cast<int>(heard_.size()) && heard_[static_cast<std::size_t>(last + 1)]) ++last;
    s.append(" ").append(std::to_string(n));
    if (last > n) s.append("-").append(std::to_string(last));
    count += last - n + 1;
    n = last;
  }
  if (s.empty()) return s;
  std::string out(count == 1 ? " node" : " nodes");
  out.append(s);
  return out;
}

// A heartbeat or boot-up from a node beyond 1..N: a drive this robot does not have.
bool Master::refuse_extra_nodes(std::string& error) const {
  for (int n = n_ + 1; n < static_cast<int>(heard_.size()); ++n) {
    if (!heard_[static_cast<std::size_t>(n)]) continue;
    error = "node " + std::to_string(n) + " is on " + cfg_.interface + " (heartbeat " + hex(kIdHeartbeatBase + static_cast<std::uint32_t>(n), 3) +
            "), but " + cfg_.robot + " has " + std::to_string(n_) + " joints, nodes 1-" + std::to_string(n_) +
            " (heard" + nodes_heard() + "): an extra drive, or drives for another robot";
    return false;
  }
  return true;
}

bool Master::reset_and_boot(std::string& error) {
  for (DriveView& d : drives_) d.booted = false;
  transmit(encode_nmt(NmtCommand::ResetCommunication, 0));
  const std::int64_t limit = port_.now_ns() + std::llround(cfg_.boot_timeout_s * 1e9);
  if (wait_for_all(&DriveView::booted, limit, 5'000'000)) {
    // Every node on the bus answers the broadcast reset with its boot-up: listen a little longer for one
    // this robot does not have.
    pump_until(port_.now_ns() + std::llround(cfg_.boot_settle_s * 1e9));
    return refuse_extra_nodes(error);
  }
  error = "no boot-up message after NMT reset communication within " + std::to_string(cfg_.boot_timeout_s) + " s from" +
          drives_without(&DriveView::booted);
  return false;
}

// One SDO request and its answer; a request without an answer within the SDO timeout is aborted
// (0x05040000 to the server, CiA 301) and sent again, up to sdo_retries more times.
bool Master::sdo_exchange(int node, const Sdo& req, const std::string& where, std::string& error) {
  const int tries = 1 + std::max(cfg_.sdo_retries, 0);
  for (int k = 0; k < tries; ++k) {
    sdo_waiting_ = true;
    sdo_done_ = false;
    sdo_node_ = node;
    if (!transmit(encode_sdo(kIdSdoRxBase + static_cast<std::uint32_t>(node), req))) {
      sdo_waiting_ = false;
      error = where + ": cannot send on " + cfg_.interface;
      return false;
    }
    const std::int64_t limit = port_.now_ns() + std::llround(cfg_.sdo_timeout_s * 1e9);
    while (!sdo_done_ && port_.now_ns() < limit) {
      port_.wait(limit);
      drain(port_.now_ns());
    }
    sdo_waiting_ = false;
    if (sdo_done_) return true;
    ++c_.sdo_timeouts;
    transmit(encode_sdo(kIdSdoRxBase + static_cast<std::uint32_t>(node), {kSdoAbort, req.object, kAbortTimeout}));
  }
  error = where + ": no answer within " + std::to_string(std::lround(cfg_.sdo_timeout_s * 1000)) + " ms, " +
          std::to_string(tries) + " tries (each aborted with " + hex(kAbortTimeout, 8) + " " + sdo_abort_text(kAbortTimeout) + ")";
  return false;
}

bool Master::sdo(int node, bool write, ObjectId o, int size, std::uint32_t& value, std::string& error) {
  Sdo req;
  req.cs = write ? sdo_download_cs(size) : kSdoUploadRequest;
  req.object = o;
  req.value = write ? value : 0;
  const char* what = write ? "SDO write" : "SDO read";
  const std::string where = joint(node) + ": " + what + " " + object_text(o);
  if (!sdo_exchange(node, req, where, error)) return false;
  const Sdo& a = sdo_answer_;
  if (a.cs == kSdoAbort) {
    error = where + " aborted: " + hex(a.value, 8) + " " + sdo_abort_text(a.value);
    return false;
  }
  if (!(a.object == o)) {
    error = where + ": the answer is for " + object_text(a.object);
    return false;
  }
  if (write ? a.cs != kSdoDownloadResponse : (a.cs >> 5) != 2 || (a.cs & 0x02) == 0) {
    error = where + ": unexpected command specifier " + hex(a.cs, 2);
    return false;
  }
  if (!write) {
    const int n = (a.cs & 0x01) != 0 ? sdo_expedited_size(a.cs) : 4;
    value = n >= 4 ? a.value : a.value & ((1u << (8 * n)) - 1u);
  }
  return true;
}

bool Master::sdo_write(int node, ObjectId o, int size, std::uint32_t value, std::string& error) {
  std::uint32_t v = value;
  if (!sdo(node, true, o, size, v, error)) return false;
  std::uint32_t back = 0;
  if (!sdo(node, false, o, size, back, error)) return false;
  const std::uint32_t mask = size >= 4 ? 0xFFFFFFFFu : (1u << (8 * size)) - 1u;
  if ((back & mask) != (value & mask)) {
    error = joint(node) + ": " + object_text(o) + " reads back " + std::to_string(back & mask) + " after writing " +
            std::to_string(value & mask);
    return false;
  }
  return true;
}

bool Master::sdo_read(int node, ObjectId o, std::uint32_t& value, std::string& error) {
  return sdo(node, false, o, 4, value, error);
}

// The identity (0x1000, 0x1018:1-2) against the expected one; a mismatch names node, object and values.
bool Master::check_identity(int node, std::string& error) {
  const struct {
    ObjectId o;
    std::uint32_t want;
    std::uint32_t mask;
    const char* what;
  } checks[] = {{kObjDeviceType, cfg_.device_type[static_cast<std::size_t>(node - 1)], 0xFFFFFFFFu, "device type"},
                {kObjVendorId, cfg_.vendor_id[static_cast<std::size_t>(node - 1)], 0xFFFFFFFFu, "vendor ID"},
                {kObjProductCode, cfg_.product_code[static_cast<std::size_t>(node - 1)], 0xFFFFFFFFu, "product code"}};
  for (const auto& c : checks) {
    std::uint32_t v = 0;
    if (!sdo_read(node, c.o, v, error)) return false;
    if ((v & c.mask) != c.want) {
      error = joint(node) + ": " + c.what + " " + object_text(c.o) + " is " + hex(v, 8) + ", the bus configuration expects " +
              hex(c.want, 8) + " (a wrong drive at this node?)";
      return false;
    }
  }
  return true;
}

// One PDO by the CiA 301 procedure, every write read back: COB-ID bit 31 set, mapping count 0, the
// entries, the count, the transmission type, the COB-ID with bit 31 clear.
bool Master::configure_pdo(int node, std::uint16_t comm, std::uint16_t map, const PdoConfig& p, std::string& error) {
  std::uint32_t cob = 0, type = 0, count = 0;
  if (!sdo_read(node, {comm, 1}, cob, error) || !sdo_read(node, {comm, 2}, type, error) ||
      !sdo_read(node, {map, 0}, count, error))
    return false;
  bool same = cob == p.cob_id && type == p.type && count == p.count;  // CiA 302: compare, write only what differs
  for (int e = 0; same && e < p.count; ++e) {
    std::uint32_t v = 0;
    if (!sdo_read(node, {map, static_cast<std::uint8_t>(e + 1)}, v, error)) return false;
    same = v == p.entry[e];
  }
  if (same) return true;
  if ((cob & kCobIdInvalid) == 0 && !sdo_write(node, {comm, 1}, 4, cob | kCobIdInvalid, error)) return false;
  if (!sdo_write(node, {map, 0}, 1, 0, error)) return false;
  for (int e = 0; e < p.count; ++e)
    if (!sdo_write(node, {map, static_cast<std::uint8_t>(e + 1)}, 4, p.entry[e], error)) return false;
  return sdo_write(node, {map, 0}, 1, p.count, error) && sdo_write(node, {comm, 2}, 1, p.type, error) &&
         sdo_write(node, {comm, 1}, 4, p.cob_id, error);
}

// The layout: RPDO1 = the command (shared frame or per node), TPDO1 = the feedback, every other PDO off; SYNC with
// its counter 1..240 (0x1019 may change only while 0x1006 is 0).
bool Master::configure_layout(int node, std::string& error) {
  const bool cia402 = cfg_.layout == Layout::Cia402;
  std::uint32_t cob = 0;
  for (int i = 1; i < kNumPdo; ++i)
    for (const std::uint16_t comm : {static_cast<std::uint16_t>(kRpdoCommBase + i), static_cast<std::uint16_t>(kTpdoCommBase + i)}) {
      if (cia402 && comm == kTpdoCommBase + 1) continue;  // TPDO2 carries velocity and torque
      if (!sdo_read(node, {comm, 1}, cob, error)) return false;
      if ((cob & kCobIdInvalid) == 0 && !sdo_write(node, {comm, 1}, 4, cob | kCobIdInvalid, error)) return false;
    }
  const PdoConfig command = cfg_.layout == Layout::Shared    ? shared_command_rpdo(node)
                            : cfg_.layout == Layout::PerNode ? per_node_command_rpdo(node)
                                                                : cia402_rpdo(node);
  const bool feedback = cia402 ? configure_pdo(node, kTpdoCommBase, kTpdoMapBase, cia402_tpdo(0, node), error) &&
                                     configure_pdo(node, kTpdoCommBase + 1, kTpdoMapBase + 1, cia402_tpdo(1, node), error)
                               : configure_pdo(node, kTpdoCommBase, kTpdoMapBase, feedback_tpdo(node), error);
  return configure_pdo(node, kRpdoCommBase, kRpdoMapBase, command, error) && feedback &&
         sdo_write(node, kObjCyclePeriod, 4, 0, error) && sdo_write(node, kObjSyncOverflow, 1, kSyncCounterMax, error);
}

bool Master::configure(int node, std::string& error) {
  const auto j = static_cast<std::size_t>(node - 1);
  if (!check_identity(node, error) || !configure_layout(node, error)) return false;
  std::uint32_t rated = 0, counts = 0;
  if (!sdo_read(node, kObjRatedTorque, rated, error)) return false;
  const double expected = cfg_.rated_torque_nm[j];
  if (std::fabs(rated * 1e-3 - expected) > 1e-3) {
    error = joint(node) + ": rated torque 0x6076 is " + std::to_string(rated * 1e-3) + " N m, the model's effort limit " +
            std::to_string(expected) + " N m (a wrong drive at this node?)";
    return false;
  }
  if (!sdo_read(node, kObjEncoderIncrements, counts, error)) return false;
  if (counts != kCountsPerRev) {
    error = joint(node) + ": encoder increments 0x608F:01 = " + std::to_string(counts) + ", the bus layout needs " +
            std::to_string(kCountsPerRev);
    return false;
  }
  const double lsb = torque_lsb(expected);
  const auto max_units = static_cast<std::uint32_t>(std::lround(std::fmin(cfg_.max_torque_nm[j], expected) / lsb));
  // The drive's slope is a protection, twice the guard's rate limit (which shapes the command).
  const auto slope = static_cast<std::uint32_t>(std::min<long long>(std::llround(2.0 * cfg_.torque_rate_limit / lsb), 0xFFFFFFFFLL));
  return sdo_write(node, kObjModeOfOperation, 1, static_cast<std::uint8_t>(kModeCyclicSyncTorque), error) &&
         sdo_write(node, kObjCyclePeriod, 4, static_cast<std::uint32_t>(period_ns_ / 1000), error) &&
         sdo_write(node, kObjHeartbeatTime, 2, static_cast<std::uint32_t>(cfg_.heartbeat_ms), error) &&
         sdo_write(node, kObjWatchdogCycles, 1, static_cast<std::uint32_t>(cfg_.watchdog_cycles), error) &&
         sdo_write(node, kObjQuickStopDamping, 4, static_cast<std::uint32_t>(std::lround(cfg_.quick_stop_damping * 1e3)), error) &&
         sdo_write(node, kObjQuickStopOption, 2, static_cast<std::uint16_t>(kQuickStopOptionStopThenDisable), error) &&
         sdo_write(node, kObjMaxTorque, 2, std::min<std::uint32_t>(max_units, kTorqueFullScale), error) &&
         sdo_write(node, kObjTorqueSlope, 4, std::max<std::uint32_t>(slope, 1), error);
}

bool Master::clear_fault(int node, std::string& error) {
  std::uint32_t sw = 0;
  if (!sdo_read(node, kObjStatusword, sw, error)) return false;
  DriveView& d = view(node);
  d.state = decode_state(static_cast<std::uint16_t>(sw));
  if (d.state != State402::Fault && d.state != State402::FaultReactionActive) return true;
  std::uint32_t code = 0;
  sdo_read(node, kObjErrorCode, code, error);
  // Fault reset: the rising edge of controlword bit 7.
  std::uint32_t zero = 0;
  if (!sdo(node, true, kObjControlword, 2, zero, error)) return false;
  std::uint32_t reset = kCwFaultReset;
  if (!sdo(node, true, kObjControlword, 2, reset, error)) return false;
  if (!sdo_read(node, kObjStatusword, sw, error)) return false;
  d.state = decode_state(static_cast<std::uint16_t>(sw));
  if (d.state == State402::Fault || d.state == State402::FaultReactionActive) {
    error = joint(node) + " is in FAULT at start-up (error code 0x603F = " + hex(code, 4) +
            (d.last_emcy_code != 0 ? ", last EMCY " + hex(d.last_emcy_code, 4) : std::string()) +
            ") and a fault reset did not clear it";
    return false;
  }
  startup_ += joint(node) + " was in FAULT (" + hex(code, 4) + "), reset; ";
  return true;
}

bool Master::switch_on(BusState& first, std::string& error) {
  // Cyclic from here: SYNC, feedback, shutdown / switch on, until every drive is SWITCHED_ON.
  const int limit = std::max(cfg_.enable_timeout_cycles, 10) * 2;
  std::int64_t next = port_.now_ns() + period_ns_;
  for (int k = 0; k < limit; ++k) {
    pump_until(next);
    drain(port_.now_ns());
    send_sync(port_.now_ns());
    collect(next + std::llround(cfg_.rx_window * static_cast<double>(period_ns_)));
    bool all = true, answered = true;
    for (int n = 1; n <= n_; ++n) {
      answered = answered && got_[static_cast<std::size_t>(n - 1)];
      all = all && got_[static_cast<std::size_t>(n - 1)] && view(n).state == State402::SwitchedOn;
    }
    send_command(nullptr, false);
    next += period_ns_;
    if (all && answered) {
      t0_ns_ = sync_ns_;  // robot time 0: the first measurement
      fill(first);
      return true;
    }
  }
  error = "the CiA 402 switch-on sequence did not reach SWITCHED_ON within " + std::to_string(limit) + " cycles:";
  for (int n = 1; n <= n_; ++n)
    if (view(n).state != State402::SwitchedOn || !got_[static_cast<std::size_t>(n - 1)])
      error.append(" ").append(joint(n)).append(got_[static_cast<std::size_t>(n - 1)] ? " refuses, in " : " sends no feedback")
          .append(got_[static_cast<std::size_t>(n - 1)] ? to_string(view(n).state) : "");
  return false;
}

std::string Master::describe_start() const {
  return "the heartbeats of " + std::to_string(n_) + " drives (" + cfg_.robot + ", nodes 1-" + std::to_string(n_) + ") on " +
         cfg_.interface + " (bus master)";
}

std::string Master::describe() const {
  return std::to_string(n_) + " drives (" + cfg_.robot + ") on " + cfg_.interface + ", bus " + state_name();
}

bool Master::start(double timeout_s, BusState& first, std::string& error) {
  if (!check_config(cfg_, error)) return false;
  if (!(cfg_.heartbeat_timeout_ms > cfg_.heartbeat_ms + 8.0 * cfg_.period_s * 1e3)) {
    error = "the heartbeat timeout (" + std::to_string(cfg_.heartbeat_timeout_ms) +
            " ms) must exceed the producer time plus 8 periods (the heartbeats wait for their SYNC slot)";
    return false;
  }
  phase_ = Phase::Starting;
  t0_ns_ = port_.now_ns();
  if (!wait_heartbeats(timeout_s, error) || !reset_and_boot(error)) return false;
  transmit(encode_nmt(NmtCommand::EnterPreOperational, 0));
  for (int n = 1; n <= n_; ++n)
    if (!configure(n, error) || !clear_fault(n, error)) return false;
  transmit(encode_nmt(NmtCommand::Start, 0));
  phase_ = Phase::Enabling;
  const MasterCounters before = c_;
  const bool ok = switch_on(first, error);
  // The start-up's SYNCs are not the loop's: the loop's counters begin with its first cycle.
  c_.loop_bus_time_s = 0.0;
  c_.cycles = 0;
  c_.lost = before.lost;
  for (DriveView& d : drives_) {
    d.lost = 0;
    d.missing_in_a_row = 0;
    d.pending_counter = 0;
    d.last_heartbeat_ns = port_.now_ns();  // the consumer starts now
  }
  startup_ += "heartbeats, NMT reset communication, boot-up (no other node), identity, PDO layout and SDO configuration of " +
              std::to_string(n_) + " drives read back, NMT start, SWITCHED_ON";
  if (!ok) phase_ = Phase::Stopped;
  return ok;
}

}  // namespace can
