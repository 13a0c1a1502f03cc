// The CANopen master of the drive bus (CiA 301 / CiA 302 style): N CiA 402 drives (node n = the robot's
// joint n; N = MasterConfig::drives, the robot's joint count, 1..kMaxDrives) on any Port (can/drive_protocol.hpp: the wire layout; can/pdo_layout.hpp: the PDO layouts;
// can/bus_budget.hpp: the bus-load budget). The loop's transport (loop/can_transport.hpp) is a thin
// adapter around it, as loop/fri_transport is around fri/'s session; tests/can drive it against the
// firmware without the loop. On this bus no robot controller adds gravity: the command is the whole torque.
//
// start() (before the loop, allocates): the configuration checked (check_config: the node count, the
// shared frame holds it); a heartbeat from each of nodes 1..N; NMT reset communication and the boot-up
// of each of them, and no boot-up or heartbeat from any other node (an extra drive, or drives for
// another robot: refused naming the node); per drive, the identity (0x1000, 0x1018 against the expected one), the PDO
// layout by CiA 301's procedure (RPDO1 = the shared command frame on 0x200, TPDO1 = the feedback, the
// other PDOs off, SYNC with counter: can/pdo_layout.hpp), the SDO configuration with read-back (0x6060 = 10 CST, 0x6072 max
// torque, 0x6087 torque slope, 0x1006 cycle period, 0x1017 heartbeat, 0x2000 watchdog cycles, 0x2001
// quick stop damping, 0x605A = 2) and the checks of the drive's constants (0x6076 rated torque = the
// URDF effort limit, 0x608F:1 encoder counts); a drive in FAULT gets one fault reset; NMT start; then
// SYNC-driven CiA 402 shutdown / switch on until every drive is SWITCHED_ON (power stage off, brake on).
// Every failure names the joint, the object and the SDO abort code or the state.
// Per cycle (noexcept, allocation-free):
//   receive(): the frames that came since the last cycle (late feedback, EMCY, heartbeats, error frames),
//              the heartbeat consumer; SYNC with the next counter; the N feedback TPDOs of that SYNC,
//              waited for until deadline + rx_window; a drive whose feedback is missing is extrapolated
//              for up to feedback_timeout_cycles - 1 SYNCs, then it is lost (feedback that comes after
//              its window is late, not lost: it is the newest state, and the drive is alive).
//   send():    the command frame for the same SYNC counter: enable operation and the target torque
//              (fixed point) for each drive.
// A drive in fault, an EMCY, a lost drive (feedback or heartbeat timeout), a drive that reboots or
// refuses to enable, bus-off: every drive gets the quick stop controlword at once and in every later
// cycle, receive() says Lost, and the report names the joint (can.stop). Frames with a wrong length,
// unknown identifiers, nodes that do not exist and error frames are counted and ignored. Every frame
// sent and received can go to a log ring (can/candump.hpp's record; written off the loop thread).
#pragma once

#include <array>
#include <cstdint>
#include <rt/spsc_ring.hpp>
#include <string>

#include "can/candump.hpp"
#include "can/drive_protocol.hpp"
#include "can/pdo_layout.hpp"

namespace can {

// The PDO layout the master writes (can/pdo_layout.hpp; bus time per layout: can/bus_budget.hpp layouts()).
//   Shared   one command frame for all drives (32 bytes for 6 or 7) + the 12-byte feedback TPDO (fits 1 kHz
//            up to 7 drives; at most kMaxSharedDrives = 12 drives)
//   PerNode  a 5-byte command RPDO per drive + the 12-byte feedback TPDO
//   Cia402   CiA 402-style mappings only (a drive that cannot be remapped): a 4-byte RPDO (0x6040, 0x6071)
//            and two 6-byte TPDOs (0x6041 + 0x6064, 0x606C + 0x6077) per drive; no SYNC counter, so a
//            feedback belongs to the SYNC whose window it arrives in
enum class Layout : std::uint8_t { Shared, PerNode, Cia402 };
const char* to_string(Layout l) noexcept;

struct MasterConfig {
  std::string interface = "vcan0";     // for messages and the report
  // The bus's nodes 1..drives, one per joint of `robot` (its joint count; the iiwa 14 by default); the
  // per-node arrays below hold kMaxDrives, the first `drives` are used.
  int drives = kNumDrives;
  std::string robot = "iiwa14";        // for messages and the report
  double period_s = 1e-3;              // the SYNC period (0x1006)
  double rx_window = 0.8;              // feedback is waited for until deadline + rx_window * period
  int heartbeat_ms = 20;               // the drives' producer heartbeat time (0x1017)
  double heartbeat_timeout_ms = 50.0;  // the master's consumer time
  int watchdog_cycles = 3;             // the drives' command watchdog (0x2000)
  int feedback_timeout_cycles = 2;     // consecutive SYNCs without a drive's feedback: the drive is lost
  int enable_timeout_cycles = 50;      // cycles a drive may take to reach OPERATION_ENABLED
  double quick_stop_damping = 10.0;    // N m s / rad (0x2001)
  std::array<double, kMaxDrives> rated_torque_nm{};  // expected 0x6076 (the URDF effort limits)
  std::array<double, kMaxDrives> max_torque_nm{};    // 0x6072 (the guard's torque limit)
  double torque_rate_limit = 2e4;      // N m / s -> 0x6087
  double sdo_timeout_s = 0.2;
  int sdo_retries = 2;                 // a timed-out SDO is aborted (0x05040000) and sent again this often
  // The identity each node must have (0x1000, 0x1018:1-2): this project's drive by default (the bus
  // configuration file, can_bus_config.hpp, sets them).
  std::array<std::uint32_t, kMaxDrives> device_type = filled(kOurDriveDeviceType),
                                             vendor_id = filled(kOurDriveVendorId),
                                             product_code = filled(kOurDriveProductCode);
  Layout layout = Layout::Shared;
  static constexpr std::array<std::uint32_t, kMaxDrives> filled(std::uint32_t v) {
    std::array<std::uint32_t, kMaxDrives> a{};
    a.fill(v);
    return a;
  }
  double boot_timeout_s = 2.0;         // for the boot-up messages after NMT reset communication
  double boot_settle_s = 0.02;         // listened on after the last boot-up: another node's boot-up is refused
  std::array<std::string, kMaxDrives> joint_names{"A1", "A2", "A3", "A4", "A5", "A6", "A7"};  // the robot's
  rt::SpscRing<LoggedFrame>* log = nullptr;  // every frame on the bus as this node sees it
};

// The configuration a bus can run: 1 <= drives <= kMaxDrives, the shared layout's frame holds them
// (shared_layout_holds), a finite positive rated torque and a name per joint. false + error naming the
// value and the limit.
bool check_config(const MasterConfig& c, std::string& error);

enum class MasterStop : std::uint8_t { None, Emcy, DriveFault, FeedbackTimeout, HeartbeatTimeout, DriveRebooted,
                                    EnableRefused, BusOff, SendError };
const char* to_string(MasterStop s) noexcept;

struct MasterCounters {
  std::uint64_t frames_sent = 0, frames_received = 0, sync_sent = 0, commands_sent = 0, feedback_received = 0;
  std::uint64_t lost = 0, late = 0, malformed = 0, unknown_id = 0, unknown_node = 0, foreign = 0;
  std::uint64_t error_frames = 0, bus_off = 0, error_passive = 0, emcy_received = 0, heartbeats_received = 0;
  std::uint64_t send_errors = 0, extrapolated = 0, cycles = 0, cycles_without_feedback = 0, sdo_timeouts = 0;
  double loop_bus_time_s = 0.0;  // the loop's frames (sent and received) at the bus's bit rates
};

struct DriveView {
  State402 state = State402::Unknown;
  NmtState nmt = NmtState::BootUp;
  bool have_heartbeat = false, booted = false;
  std::int64_t last_heartbeat_ns = 0, last_frame_ns = 0;
  std::uint64_t emcy = 0, faults = 0, lost = 0, late = 0, missing_in_a_row = 0;
  std::uint16_t last_emcy_code = 0;
  std::uint8_t last_emcy_register = 0, flags = 0;
  double last_emcy_t = -1.0;
  std::uint8_t pending_counter = 0;  // a SYNC whose feedback is missing (0: none)
  double q = 0.0, v = 0.0, tau = 0.0, lsb = 1.0;
  std::uint64_t enable_cycles = 0;   // cycles commanded to enable without being enabled
  double max_quantisation_nm = 0.0;
};

struct StopEvent {
  MasterStop reason = MasterStop::None;
  int node = 0;          // 0: not one drive (bus-off)
  std::uint64_t cycle = 0;
  double t = 0.0;
  std::uint32_t detail = 0;  // EMCY code, the state, the missing SYNCs
  double since_last_frame_ms = 0.0;  // the drive's silence when it was declared lost
};

// One sample of the arm as the bus carries it: robot time (s since the first measurement) and per joint
// position, velocity and torque.
struct BusState {
  double t = 0.0;
  std::array<double, kMaxDrives> q{}, v{}, tau{};  // the first MasterConfig::drives are the joints'
};
using JointTorques = std::array<double, kMaxDrives>;
enum class CycleStatus : std::uint8_t { Fresh, Lost };

// The most frames one drain reads: the rest stays queued for the next (collect() drains again until its
// window ends), so a flooding sender cannot hold the cycle in the receive loop. At 1 kHz a cycle carries
// about 20 frames of the drives; 256 leaves room for a backlog after a stall.
inline constexpr int kMaxDrainFrames = 256;

class Master {
 public:
  Master(const MasterConfig& c, Port& port);

  std::string describe_start() const;
  bool start(double timeout_s, BusState& first, std::string& error);
  std::string describe() const;
  // Per cycle (noexcept, allocation-free): SYNC, the feedback of every drive (Fresh), or Lost once the
  // bus is stopped (every drive quick-stopped).
  CycleStatus receive(std::int64_t deadline_ns, BusState& m) noexcept;
  bool send(const JointTorques& tau_wire) noexcept;
  bool may_command() const noexcept;
  const char* state_name() const noexcept;

  const MasterCounters& can_counters() const noexcept { return c_; }
  const MasterConfig& config() const noexcept { return cfg_; }
  int drives() const noexcept { return n_; }  // the bus's node count
  const DriveView& drive(int node) const noexcept { return drives_[static_cast<std::size_t>(node - 1)]; }
  const StopEvent& stop_event() const noexcept { return stop_; }
  const std::string& startup() const noexcept { return startup_; }
  bool stopped() const noexcept { return phase_ == Phase::Stopped; }

  // After the loop of a run that ended well: two periods of SYNC + shutdown (every drive leaves
  // OPERATION_ENABLED without a fault, its brake closes), then NMT pre-operational. Blocks ~2 periods.
  // A stopped bus (every drive quick-stopped) stays as it is.
  void stop() noexcept;

  enum class Phase : std::uint8_t { Idle = 0, Starting = 1, Enabling = 2, Operational = 3, Stopped = 4, Finished = 5 };
  Phase phase() const noexcept { return phase_; }

 private:
  // master_startup.cpp
  bool wait_for_all(bool DriveView::*flag, std::int64_t limit_ns, std::int64_t poll_ns);  // false: timed out
  std::string drives_without(bool DriveView::*flag) const;  // " A3 A5"
  bool wait_heartbeats(double timeout_s, std::string& error);
  std::string nodes_heard() const;  // " nodes 1-6" of the heartbeats / boot-ups so far
  bool refuse_extra_nodes(std::string& error) const;
  bool reset_and_boot(std::string& error);
  bool configure(int node, std::string& error);
  bool check_identity(int node, std::string& error);
  bool configure_layout(int node, std::string& error);
  bool configure_pdo(int node, std::uint16_t comm, std::uint16_t map, const PdoConfig& p, std::string& error);
  bool clear_fault(int node, std::string& error);
  bool switch_on(BusState& first, std::string& error);
  bool sdo(int node, bool write, ObjectId o, int size, std::uint32_t& value, std::string& error);
  bool sdo_exchange(int node, const Sdo& req, const std::string& where, std::string& error);
  bool sdo_write(int node, ObjectId o, int size, std::uint32_t value, std::string& error);
  bool sdo_read(int node, ObjectId o, std::uint32_t& value, std::string& error);
  std::string joint(int node) const;
  void pump_until(std::int64_t until_ns) noexcept;

  // master.cpp
  void dispatch(const Frame& f, std::int64_t now) noexcept;
  void drain(std::int64_t now) noexcept;
  void on_feedback(int node, const Frame& f, std::int64_t now) noexcept;
  void on_cia402_feedback(int node, int part, const Frame& f) noexcept;
  void take_state(DriveView& d, std::uint16_t statusword) noexcept;
  void on_emcy(int node, const Frame& f, std::int64_t now) noexcept;
  void on_heartbeat(int node, const Frame& f, std::int64_t now) noexcept;
  bool transmit(Frame f) noexcept;
  void log(const Frame& f) noexcept;
  bool send_sync(std::int64_t now) noexcept;
  bool send_command(const JointTorques* tau, bool quick_stop) noexcept;
  bool transmit_command(const CommandPdo& c) noexcept;  // the layout's frame(s)
  void collect(std::int64_t until_ns) noexcept;
  void check_health(std::int64_t now) noexcept;
  void quick_stop_all(MasterStop reason, int node, std::uint32_t detail, std::int64_t now) noexcept;
  void fill(BusState& m) const noexcept;
  double t_of(std::int64_t ns) const noexcept { return 1e-9 * static_cast<double>(ns - t0_ns_); }
  DriveView& view(int node) noexcept { return drives_[static_cast<std::size_t>(node - 1)]; }

  MasterConfig cfg_;
  Port& port_;
  Phase phase_ = Phase::Idle;
  int n_ = kNumDrives;  // cfg_.drives within 0..kMaxDrives (start() refuses a count check_config does not take)
  std::array<DriveView, kMaxDrives> drives_{};
  std::array<bool, kMaxDrives> got_{};
  std::array<std::uint8_t, kMaxDrives> parts_{};  // Cia402 layout: bit 0 TPDO1, bit 1 TPDO2 of this SYNC
  std::array<bool, 0x80> heard_{};  // node IDs 1..127 whose heartbeat or boot-up came during start-up
  std::uint8_t counter_ = 0;  // the last SYNC's counter
  bool collecting_ = false;
  std::int64_t period_ns_ = 1'000'000, t0_ns_ = 0, sync_ns_ = 0;
  bool sdo_waiting_ = false, sdo_done_ = false;
  int sdo_node_ = 0;
  Sdo sdo_answer_{};
  MasterCounters c_;
  StopEvent stop_;
  std::string startup_;  // what start() did (for the report)
  bool fdf_on_rx_ = false;  // the kernel marks FD frames with CANFD_FDF: log ours as candump sees them
};

}  // namespace can
