// The drive bus: the wire layout shared by the bus master (loop/can_transport) and the drive firmware
// (firmware/). CANopen (CiA 301 v4.2) identifiers and services, CiA 402 drive profile semantics. Every
// service that fits in 8 bytes (NMT, SYNC, EMCY, SDO, heartbeat, PDOs of <= 8 bytes) is a classic CAN
// frame, so a classic CiA 301 master works; PDOs longer than 8 bytes are CAN FD with bit rate switch
// (nominal 1 Mbit/s, data 8 Mbit/s: can/bus_budget.hpp). Either side accepts a short service in either
// format.
//
// Identifiers (11-bit, the CiA 301 predefined connection set; node n = 1..N = the robot's joint n, N its
// joint count: seven on the iiwa 14 and the Panda, six on the UR5):
//   0x000           NMT             master -> all   2 bytes: command, node (0 = all)
//   0x080 (0x1005)  SYNC            master -> all   0 bytes (0x1019 = 0) or 1 byte: counter 1..0x1019
//   0x080 + node    EMCY (0x1014)   drive -> master 8 bytes: error code, error register 0x1001, 5 bytes
//   0x180 + node    TPDO1           drive -> master default 0x6041; the master maps the feedback
//                                   (FeedbackPdo, 12 bytes, pdo_layout.hpp), one per SYNC
//   0x200 + node    RPDO1           master -> drive default 0x6040; the master may instead configure one
//                                   shared command frame for all drives on 0x200 (CommandPdo, 4 + 4 N
//                                   bytes padded to a CAN FD length, 32 for N = 6 or 7: each drive maps
//                                   its own 4-byte slot, dummy entries for the rest)
//   0x580 + node    SDO response    drive -> master 8 bytes, CiA 301 expedited and segmented transfer
//   0x600 + node    SDO request     master -> drive 8 bytes
//   0x700 + node    heartbeat       drive -> master 1 byte: NMT state (0x00 boot-up)
// Every multi-byte value is little-endian (CANopen). A frame whose length is not the one given here is
// malformed (counted and ignored by either side).
//
// Fixed-point scaling (the drive's objects; docs in README "The drive bus"):
//   torque (target 0x6071 slot, actual in the TPDO, max torque 0x6072): INTEGER16 in units of
//     rated torque (0x6076, = the joint's URDF effort limit) / 30000, so +-30000 = +-effort limit,
//     quantisation step effort/30000 (10.7 mNm on A1/A2, 1.33 mNm on A6/A7), error <= step/2;
//     -32768 (kInvalidTorque) is "no valid value" (a non-finite torque): the drive never applies it.
//   position (0x6064): INTEGER32 encoder counts, 2^20 counts per joint revolution (0x608F), 6.0 urad.
//   velocity: INTEGER16 in 2^-13 rad/s (0.12 mrad/s), range +-4 rad/s (saturates, flagged).
// Header-only, constexpr/noexcept, no allocation, no controller code: the firmware includes it.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <iterator>

#include "can/frame.hpp"

namespace can {

// The bus's node count N is the robot's joint count (MasterConfig::drives); the master's per-drive state
// has a fixed capacity of kMaxDrives nodes (no allocation in the loop). kNumDrives is the iiwa 14's seven,
// the default configuration.
inline constexpr int kMaxDrives = 16;  // node IDs 1..N, N <= kMaxDrives
inline constexpr int kNumDrives = 7;   // the iiwa 14's drives, nodes 1..7: the default N
// A node of a bus of `drives` nodes (the iiwa's seven unless told).
constexpr bool valid_node(int node, int drives = kNumDrives) noexcept { return node >= 1 && node <= drives && node <= kMaxDrives; }

// --- identifiers -------------------------------------------------------------------------------------
inline constexpr std::uint32_t kIdNmt = 0x000;
inline constexpr std::uint32_t kIdSync = 0x080;
inline constexpr std::uint32_t kIdEmcyBase = 0x080;
inline constexpr std::uint32_t kIdTpdo1Base = 0x180;
inline constexpr std::uint32_t kIdCommand = 0x200;
inline constexpr std::uint32_t kIdSdoTxBase = 0x580;  // server (drive) -> client (master)
inline constexpr std::uint32_t kIdSdoRxBase = 0x600;  // client -> server
inline constexpr std::uint32_t kIdHeartbeatBase = 0x700;

// --- lengths ---------------------------------------------------------------------------------------
inline constexpr int kNmtLen = 2, kSyncLen = 1, kSyncNoCounterLen = 0, kEmcyLen = 8, kFeedbackLen = 12, kSdoLen = 8,
                     kHeartbeatLen = 1;
inline constexpr int kCommandSlotOffset = 4, kCommandSlotLen = 4;
// The shared command frame of a bus of `drives` nodes: the bytes its slots fill, and the frame's length
// (the next CAN FD length, the padding sent as zeros; 0 when no CAN FD frame holds them).
constexpr int command_mapped_len(int drives) noexcept { return kCommandSlotOffset + kCommandSlotLen * drives; }
constexpr int command_len(int drives) noexcept {
  for (int len = command_mapped_len(drives); len <= kMaxFdLen; ++len)
    if (valid_fd_length(len)) return len;
  return 0;
}
inline constexpr int kCommandLen = command_len(kNumDrives);  // the iiwa's seven drives: 32
static_assert(valid_fd_length(kFeedbackLen) && kCommandLen == 32, "PDO lengths must be CAN FD lengths");

// --- NMT (CiA 301) -----------------------------------------------------------------------------------
enum class NmtCommand : std::uint8_t { Start = 0x01, Stop = 0x02, EnterPreOperational = 0x80, ResetNode = 0x81,
                                       ResetCommunication = 0x82 };
enum class NmtState : std::uint8_t { BootUp = 0x00, Stopped = 0x04, Operational = 0x05, PreOperational = 0x7F };
constexpr const char* to_string(NmtState s) noexcept {
  switch (s) {
    case NmtState::BootUp: return "BOOT_UP";
    case NmtState::Stopped: return "STOPPED";
    case NmtState::Operational: return "OPERATIONAL";
    case NmtState::PreOperational: return "PRE_OPERATIONAL";
  }
  return "UNKNOWN";
}
constexpr bool valid_nmt_state(std::uint8_t v) noexcept { return v == 0x00 || v == 0x04 || v == 0x05 || v == 0x7F; }

// --- CiA 402 power state machine ---------------------------------------------------------------------
enum class State402 : std::uint8_t { NotReadyToSwitchOn, SwitchOnDisabled, ReadyToSwitchOn, SwitchedOn,
                                     OperationEnabled, QuickStopActive, FaultReactionActive, Fault, Unknown };
constexpr const char* to_string(State402 s) noexcept {
  constexpr const char* kNames[] = {"NOT_READY_TO_SWITCH_ON", "SWITCH_ON_DISABLED", "READY_TO_SWITCH_ON", "SWITCHED_ON",
                                    "OPERATION_ENABLED", "QUICK_STOP_ACTIVE", "FAULT_REACTION_ACTIVE", "FAULT",
                                    "UNKNOWN"};  // in enumerator order
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "UNKNOWN";
}

// Statusword (0x6041) bits.
inline constexpr std::uint16_t kSwReadyToSwitchOn = 1u << 0, kSwSwitchedOn = 1u << 1, kSwOperationEnabled = 1u << 2,
                               kSwFault = 1u << 3, kSwVoltageEnabled = 1u << 4, kSwQuickStop = 1u << 5,
                               kSwSwitchOnDisabled = 1u << 6, kSwWarning = 1u << 7, kSwRemote = 1u << 9,
                               kSwTargetReached = 1u << 10, kSwInternalLimit = 1u << 11,
                               kSwFollowsCommand = 1u << 12;  // CST: the drive follows the target torque

// The state from a statusword: CiA 402's masks (x = don't care).
constexpr State402 decode_state(std::uint16_t sw) noexcept {
  if ((sw & 0x4F) == 0x00) return State402::NotReadyToSwitchOn;   // x0xx 0000
  if ((sw & 0x4F) == 0x40) return State402::SwitchOnDisabled;     // x1xx 0000
  if ((sw & 0x6F) == 0x21) return State402::ReadyToSwitchOn;      // x01x 0001
  if ((sw & 0x6F) == 0x23) return State402::SwitchedOn;           // x01x 0011
  if ((sw & 0x6F) == 0x27) return State402::OperationEnabled;     // x01x 0111
  if ((sw & 0x6F) == 0x07) return State402::QuickStopActive;      // x00x 0111
  if ((sw & 0x4F) == 0x0F) return State402::FaultReactionActive;  // x0xx 1111
  if ((sw & 0x4F) == 0x08) return State402::Fault;                // x0xx 1000
  return State402::Unknown;
}
// The state bits of a statusword for a state (voltage enabled in every powered state).
constexpr std::uint16_t state_bits(State402 s) noexcept {
  switch (s) {
    case State402::NotReadyToSwitchOn: return 0x0000;
    case State402::SwitchOnDisabled: return 0x0040;
    case State402::ReadyToSwitchOn: return 0x0021 | kSwVoltageEnabled;
    case State402::SwitchedOn: return 0x0023 | kSwVoltageEnabled;
    case State402::OperationEnabled: return 0x0027 | kSwVoltageEnabled;
    case State402::QuickStopActive: return 0x0007 | kSwVoltageEnabled;
    case State402::FaultReactionActive: return 0x000F | kSwVoltageEnabled;
    case State402::Fault: return 0x0008;
    case State402::Unknown: return 0x0000;
  }
  return 0;
}

// Controlword (0x6040) commands; bits 0 switch on, 1 enable voltage, 2 quick stop (active low),
// 3 enable operation, 7 fault reset (rising edge).
inline constexpr std::uint16_t kCwShutdown = 0x0006, kCwSwitchOn = 0x0007, kCwEnableOperation = 0x000F,
                               kCwDisableVoltage = 0x0000, kCwQuickStop = 0x0002, kCwDisableOperation = 0x0007,
                               kCwFaultReset = 0x0080;
enum class Command402 : std::uint8_t { None, Shutdown, SwitchOn, EnableOperation, DisableVoltage, QuickStop,
                                       FaultReset };
constexpr const char* to_string(Command402 c) noexcept {
  // In enumerator order; switch_on is also "disable operation" from Operation enabled.
  constexpr const char* kNames[] = {"none", "shutdown", "switch_on", "enable_operation", "disable_voltage", "quick_stop",
                                    "fault_reset"};
  const auto i = static_cast<std::size_t>(c);
  return i < std::size(kNames) ? kNames[i] : "none";
}
// The command of a controlword, given the previous one (fault reset is the 0 -> 1 edge of bit 7).
constexpr Command402 decode_command(std::uint16_t cw, std::uint16_t previous) noexcept {
  if ((cw & 0x80) != 0 && (previous & 0x80) == 0) return Command402::FaultReset;
  if ((cw & 0x80) != 0) return Command402::None;  // bit 7 held: no other command (CiA 402)
  if ((cw & 0x02) == 0x00) return Command402::DisableVoltage;   // 0xxx xx0x
  if ((cw & 0x06) == 0x02) return Command402::QuickStop;        // 0xxx x01x
  if ((cw & 0x07) == 0x06) return Command402::Shutdown;         // 0xxx x110
  if ((cw & 0x0F) == 0x07) return Command402::SwitchOn;         // 0xxx 0111
  if ((cw & 0x0F) == 0x0F) return Command402::EnableOperation;  // 0xxx 1111
  return Command402::None;
}

inline constexpr std::int8_t kModeCyclicSyncTorque = 10;  // 0x6060 / 0x6061: CST

// --- object dictionary entries the master configures or reads (index, sub-index) -----------------------
struct ObjectId {
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  constexpr bool operator==(const ObjectId&) const noexcept = default;
};
inline constexpr ObjectId kObjDeviceType{0x1000, 0};            // UNSIGNED32, ro
inline constexpr ObjectId kObjErrorRegister{0x1001, 0};         // UNSIGNED8, ro
inline constexpr ObjectId kObjCobIdSync{0x1005, 0};             // UNSIGNED32: 0x80 (bit 30: producer)
inline constexpr ObjectId kObjDeviceName{0x1008, 0};            // VISIBLE_STRING, const (segmented)
inline constexpr ObjectId kObjCobIdEmcy{0x1014, 0};             // UNSIGNED32: 0x80 + node (bit 31: off)
inline constexpr ObjectId kObjSyncOverflow{0x1019, 0};          // UNSIGNED8: 0 = SYNC without counter
inline constexpr ObjectId kObjCyclePeriod{0x1006, 0};           // UNSIGNED32 us: the SYNC period (watchdog base)
inline constexpr ObjectId kObjHeartbeatTime{0x1017, 0};         // UNSIGNED16 ms: producer heartbeat time
inline constexpr ObjectId kObjIdentityCount{0x1018, 0};         // UNSIGNED8, const: 4
inline constexpr ObjectId kObjVendorId{0x1018, 1};              // UNSIGNED32, ro
inline constexpr ObjectId kObjProductCode{0x1018, 2};           // UNSIGNED32, ro
inline constexpr ObjectId kObjRevision{0x1018, 3};              // UNSIGNED32, ro
inline constexpr ObjectId kObjSerial{0x1018, 4};                // UNSIGNED32, ro
inline constexpr ObjectId kObjWatchdogCycles{0x2000, 0};        // UNSIGNED8: SYNC periods without a command -> fault
inline constexpr ObjectId kObjQuickStopDamping{0x2001, 0};      // UNSIGNED32 mNm s/rad: the damped stop's D
inline constexpr ObjectId kObjCommandCounter{0x2002, 0};        // UNSIGNED8, rw, RPDO: the SYNC a command answers
inline constexpr ObjectId kObjVelocityCompact{0x2003, 0};       // INTEGER16 2^-13 rad/s, ro, TPDO
inline constexpr ObjectId kObjFeedbackCounter{0x2004, 0};       // UNSIGNED8, ro, TPDO: the SYNC sampled
inline constexpr ObjectId kObjFeedbackFlags{0x2005, 0};         // UNSIGNED8, ro, TPDO: kFb* flags
inline constexpr ObjectId kObjErrorCode{0x603F, 0};             // UNSIGNED16, ro: the last fault's EMCY code
inline constexpr ObjectId kObjControlword{0x6040, 0};           // UNSIGNED16
inline constexpr ObjectId kObjStatusword{0x6041, 0};            // UNSIGNED16, ro
inline constexpr ObjectId kObjQuickStopOption{0x605A, 0};       // INTEGER16: 2 = stop, then switch on disabled
inline constexpr ObjectId kObjModeOfOperation{0x6060, 0};       // INTEGER8: 10 = CST
inline constexpr ObjectId kObjModeDisplay{0x6061, 0};           // INTEGER8, ro
inline constexpr ObjectId kObjTargetTorque{0x6071, 0};          // INTEGER16 torque units (also in the RPDO)
inline constexpr ObjectId kObjMaxTorque{0x6072, 0};             // UNSIGNED16 torque units
inline constexpr ObjectId kObjRatedTorque{0x6076, 0};           // UNSIGNED32 mNm, ro: the joint's effort limit
inline constexpr ObjectId kObjTorqueSlope{0x6087, 0};           // UNSIGNED32 torque units per second
inline constexpr ObjectId kObjEncoderIncrements{0x608F, 1};     // UNSIGNED32, ro: counts per revolution
inline constexpr ObjectId kObjPositionActual{0x6064, 0};        // INTEGER32 counts, ro, TPDO
inline constexpr ObjectId kObjVelocityActual{0x606C, 0};        // INTEGER32 2^-13 rad/s, ro, TPDO
inline constexpr ObjectId kObjTorqueActual{0x6077, 0};          // INTEGER16 torque units, ro, TPDO
inline constexpr ObjectId kObjSupportedModes{0x6502, 0};        // UNSIGNED32, ro: bit 9 = CST

// CiA 301 PDO objects: communication 0x1400 + i (RPDO) / 0x1800 + i (TPDO), mapping 0x1600 + i / 0x1A00 + i.
inline constexpr std::uint16_t kRpdoCommBase = 0x1400, kRpdoMapBase = 0x1600, kTpdoCommBase = 0x1800,
                               kTpdoMapBase = 0x1A00;
inline constexpr std::uint32_t kCobIdInvalid = 0x80000000u;  // COB-ID bit 31: the PDO (EMCY, ...) does not exist
inline constexpr std::uint32_t kCobIdSyncProducer = 0x40000000u;  // 0x1005 bit 30: this node generates SYNC
inline constexpr std::uint32_t kCobIdFrame29 = 0x20000000u;  // bit 29: 29-bit identifier (not offered here)
// A mapping entry: index (16 bits), sub-index (8), length in bits (8).
constexpr std::uint32_t map_entry(ObjectId o, int bits) noexcept {
  return (static_cast<std::uint32_t>(o.index) << 16) | (static_cast<std::uint32_t>(o.sub) << 8) |
         static_cast<std::uint32_t>(bits);
}
constexpr ObjectId map_object(std::uint32_t entry) noexcept {
  return {static_cast<std::uint16_t>(entry >> 16), static_cast<std::uint8_t>(entry >> 8)};
}
constexpr int map_bits(std::uint32_t entry) noexcept { return static_cast<int>(entry & 0xFF); }
// Dummy entries (CiA 301: the data type indices, an RPDO's "do not care" space).
inline constexpr ObjectId kDummyU8{0x0005, 0}, kDummyU16{0x0006, 0}, kDummyU32{0x0007, 0};
// CiA 402 0x6502 bits.
inline constexpr std::uint32_t kModeBitCst = 1u << 9;

inline constexpr std::int16_t kQuickStopOptionStopThenDisable = 2;

// The identity of this project's drive (firmware/): 0x1000 and 0x1018:1-3. Placeholder values: no CiA
// vendor ID is assigned to this project (0 = none); a product replaces them with its CiA-assigned vendor
// ID and its own product code and revision (major.minor in the high / low 16 bits, CiA 301).
inline constexpr std::uint32_t kOurDriveDeviceType = 0x00020192;  // CiA 402 (0x0192), servo drive (0x02)
inline constexpr std::uint32_t kOurDriveVendorId = 0x00000000;
inline constexpr std::uint32_t kOurDriveProductCode = 0x00140402;  // iiwa 14 joint drive, CiA 402 CST
inline constexpr std::uint32_t kOurDriveRevision = 0x00010000;     // 1.0
inline constexpr std::uint16_t kProfileCia402 = 0x0192;           // 0x1000 bits 0-15

// --- fixed-point scaling -----------------------------------------------------------------------------
inline constexpr int kTorqueFullScale = 30000;             // torque units at the rated torque
inline constexpr std::int16_t kInvalidTorque = -32768;     // "no valid value": never applied
inline constexpr std::uint32_t kCountsPerRev = 1u << 20;   // 0x608F:1
inline constexpr double kRadPerCount = 2.0 * M_PI / static_cast<double>(kCountsPerRev);
inline constexpr double kVelocityLsb = 1.0 / 8192.0;       // rad/s per unit

// Torque step of a joint whose rated torque (0x6076) is rated_nm.
constexpr double torque_lsb(double rated_nm) noexcept { return rated_nm / kTorqueFullScale; }

// Saturating rounding to INTEGER16 (never kInvalidTorque: -32767 is the lowest value); NaN/Inf -> invalid.
inline std::int16_t torque_to_raw(double nm, double lsb) noexcept {
  if (!std::isfinite(nm) || !(lsb > 0.0)) return kInvalidTorque;
  const double u = std::nearbyint(nm / lsb);
  if (u >= 32767.0) return 32767;
  if (u <= -32767.0) return -32767;
  return static_cast<std::int16_t>(u);
}
inline double raw_to_torque(std::int16_t raw, double lsb) noexcept {
  return raw == kInvalidTorque ? NAN : raw * lsb;
}
inline std::int32_t rad_to_counts(double rad) noexcept {
  const double c = std::nearbyint(rad / kRadPerCount);
  if (!std::isfinite(c)) return 0;
  return c >= 2147483647.0 ? 2147483647 : (c <= -2147483647.0 ? -2147483647 : static_cast<std::int32_t>(c));
}
inline double counts_to_rad(std::int32_t counts) noexcept { return counts * kRadPerCount; }
// Saturating; *saturated set when |v| exceeds the range (or v is not finite: 0).
inline std::int16_t velocity_to_raw(double v, bool* saturated) noexcept {
  if (!std::isfinite(v)) {
    if (saturated) *saturated = true;
    return 0;
  }
  const double u = std::nearbyint(v / kVelocityLsb);
  const bool sat = u > 32767.0 || u < -32767.0;
  if (saturated) *saturated = sat;
  return static_cast<std::int16_t>(u > 32767.0 ? 32767.0 : (u < -32767.0 ? -32767.0 : u));
}
inline double raw_to_velocity(std::int16_t raw) noexcept { return raw * kVelocityLsb; }

// --- little-endian helpers ---------------------------------------------------------------------------
inline void put_u16(std::uint8_t* p, std::uint16_t v) noexcept {
  p[0] = static_cast<std::uint8_t>(v);
  p[1] = static_cast<std::uint8_t>(v >> 8);
}
inline void put_u32(std::uint8_t* p, std::uint32_t v) noexcept {
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(v >> (8 * i));
}
inline std::uint16_t get_u16(const std::uint8_t* p) noexcept {
  return static_cast<std::uint16_t>(p[0] | (p[1] << 8));
}
inline std::uint32_t get_u32(const std::uint8_t* p) noexcept {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8) |
         (static_cast<std::uint32_t>(p[2]) << 16) | (static_cast<std::uint32_t>(p[3]) << 24);
}

// --- PDOs ----------------------------------------------------------------------------------------------
// TPDO1 flags byte (manufacturer-specific, byte 11).
inline constexpr std::uint8_t kFbTorqueClamped = 0x01;   // the last command exceeded 0x6072 (clamped)
inline constexpr std::uint8_t kFbInvalidCommand = 0x02;  // the last command was kInvalidTorque (not applied)
inline constexpr std::uint8_t kFbSlewLimited = 0x04;     // the torque slope 0x6087 limited the output
inline constexpr std::uint8_t kFbVelocitySaturated = 0x08;
inline constexpr std::uint8_t kFbWatchdog = 0x10;        // the command watchdog tripped (since the last reset)

// A PDO of len bytes as the bus carries it: classic up to 8 bytes, CAN FD with BRS above (len a CAN FD length).
inline Frame pdo_frame(std::uint32_t id, int len) noexcept {
  return len <= kMaxClassicLen ? Frame::classic(id, static_cast<std::uint8_t>(len))
                               : Frame::fd_brs(id, static_cast<std::uint8_t>(len));
}

struct FeedbackPdo {  // 0x180 + node, 12 bytes
  std::uint16_t statusword = 0;
  std::int32_t position = 0;   // counts
  std::int16_t velocity = 0;   // kVelocityLsb
  std::int16_t torque = 0;     // torque units
  std::uint8_t sync_counter = 0;  // the SYNC this feedback answers
  std::uint8_t flags = 0;
};
struct CommandSlot {
  std::uint16_t controlword = 0;
  std::int16_t target_torque = 0;
};
struct CommandPdo {  // 0x200, command_len(N) bytes: counter, 3 reserved, then N slots of 4 bytes
  std::uint8_t sync_counter = 0;  // the SYNC whose feedback this command answers
  CommandSlot slot[kMaxDrives];   // node n's in slot[n - 1]; the per-node layouts send the same slots
};

inline Frame encode_feedback(int node, const FeedbackPdo& p) noexcept {
  Frame f = Frame::fd_brs(kIdTpdo1Base + static_cast<std::uint32_t>(node), kFeedbackLen);
  put_u16(f.data, p.statusword);
  put_u32(f.data + 2, static_cast<std::uint32_t>(p.position));
  put_u16(f.data + 6, static_cast<std::uint16_t>(p.velocity));
  put_u16(f.data + 8, static_cast<std::uint16_t>(p.torque));
  f.data[10] = p.sync_counter;
  f.data[11] = p.flags;
  return f;
}
inline FeedbackPdo decode_feedback(const Frame& f) noexcept {  // the caller checked id and length
  FeedbackPdo p;
  p.statusword = get_u16(f.data);
  p.position = static_cast<std::int32_t>(get_u32(f.data + 2));
  p.velocity = static_cast<std::int16_t>(get_u16(f.data + 6));
  p.torque = static_cast<std::int16_t>(get_u16(f.data + 8));
  p.sync_counter = f.data[10];
  p.flags = f.data[11];
  return p;
}
// The shared command frame of a bus of `drives` nodes (command_len(drives) != 0: can/pdo_layout.hpp
// shared_layout_holds; classic up to 8 bytes, as every PDO).
inline Frame encode_command(const CommandPdo& c, int drives = kNumDrives) noexcept {
  Frame f = pdo_frame(kIdCommand, command_len(drives));
  f.data[0] = c.sync_counter;
  for (int n = 0; n < drives && n < kMaxDrives; ++n) {
    std::uint8_t* s = f.data + kCommandSlotOffset + kCommandSlotLen * n;
    put_u16(s, c.slot[n].controlword);
    put_u16(s + 2, static_cast<std::uint16_t>(c.slot[n].target_torque));
  }
  return f;
}
// One drive's slot of a command frame (node 1..N, the caller checked the frame's length).
inline CommandSlot decode_command_slot(const Frame& f, int node) noexcept {
  const std::uint8_t* s = f.data + kCommandSlotOffset + kCommandSlotLen * (node - 1);
  return {get_u16(s), static_cast<std::int16_t>(get_u16(s + 2))};
}

// --- SYNC, NMT, heartbeat, EMCY ------------------------------------------------------------------------
inline constexpr std::uint8_t kSyncCounterMax = 240;  // 0x1019: the counter runs 1..240
constexpr std::uint8_t next_sync_counter(std::uint8_t c) noexcept {
  return c >= kSyncCounterMax ? 1 : static_cast<std::uint8_t>(c + 1);
}
inline Frame encode_sync(std::uint8_t counter) noexcept {
  Frame f = Frame::classic(kIdSync, kSyncLen);
  f.data[0] = counter;
  return f;
}
inline Frame encode_sync_without_counter() noexcept { return Frame::classic(kIdSync, kSyncNoCounterLen); }
inline Frame encode_nmt(NmtCommand c, std::uint8_t node) noexcept {
  Frame f = Frame::classic(kIdNmt, kNmtLen);
  f.data[0] = static_cast<std::uint8_t>(c);
  f.data[1] = node;
  return f;
}
inline Frame encode_heartbeat(int node, NmtState s) noexcept {
  Frame f = Frame::classic(kIdHeartbeatBase + static_cast<std::uint32_t>(node), kHeartbeatLen);
  f.data[0] = static_cast<std::uint8_t>(s);
  return f;
}

// EMCY error codes (CiA 301 / CiA 402) used here.
inline constexpr std::uint16_t kEmcyNoError = 0x0000;         // error reset / no error
inline constexpr std::uint16_t kEmcyGeneric = 0x1000;
inline constexpr std::uint16_t kEmcyDriveTemperature = 0x4310;  // excess temperature, drive
inline constexpr std::uint16_t kEmcyCommunication = 0x8100;   // communication, generic (SYNC lost)
inline constexpr std::uint16_t kEmcyHeartbeat = 0x8130;       // life guard / heartbeat error
inline constexpr std::uint16_t kEmcyRpdoTimeout = 0x8250;     // RPDO timeout (the command watchdog)
inline constexpr std::uint16_t kEmcyProtocol = 0x8200;        // protocol error (e.g. NMT stop while enabled)
inline constexpr std::uint16_t kEmcySyncLength = 0x8240;      // unexpected SYNC data length
// Error register 0x1001 bits.
inline constexpr std::uint8_t kErrRegGeneric = 0x01, kErrRegTemperature = 0x08, kErrRegCommunication = 0x10;

struct Emcy {
  std::uint16_t code = 0;
  std::uint8_t error_register = 0;
  std::uint8_t state = 0;          // manufacturer bytes: the drive's CiA 402 state (State402)
  std::uint8_t sync_counter = 0;   // the last SYNC the drive saw
  std::uint16_t detail = 0;        // e.g. the SYNC periods since the last command
};
inline Frame encode_emcy_on(std::uint32_t id, const Emcy& e) noexcept {  // id: from 0x1014
  Frame f = Frame::classic(id, kEmcyLen);
  put_u16(f.data, e.code);
  f.data[2] = e.error_register;
  f.data[3] = e.state;
  f.data[4] = e.sync_counter;
  put_u16(f.data + 5, e.detail);
  return f;
}
inline Frame encode_emcy(int node, const Emcy& e) noexcept {  // on the default 0x80 + node
  return encode_emcy_on(kIdEmcyBase + static_cast<std::uint32_t>(node), e);
}
inline Emcy decode_emcy(const Frame& f) noexcept {
  return {get_u16(f.data), f.data[2], f.data[3], f.data[4], get_u16(f.data + 5)};
}

// --- SDO, CiA 301 expedited and segmented transfer ------------------------------------------------------
// byte 0: command specifier; 1-2 index; 3 sub-index; 4-7 data (LE) or the abort code. Segmented upload:
// initiate response 0x41 with the size in bytes 4-7, then upload segment requests 0x60 / 0x70 (toggle
// bit 4) each answered by a segment: bits 4 toggle, 3-1 bytes not used of 7, 0 last segment; data 1-7.
inline constexpr std::uint8_t kSdoUploadRequest = 0x40;   // ccs 2
inline constexpr std::uint8_t kSdoDownloadResponse = 0x60;
inline constexpr std::uint8_t kSdoAbort = 0x80;
inline constexpr std::uint8_t kSdoUploadSegmentRequest = 0x60;  // ccs 3, | 0x10 toggle
inline constexpr std::uint8_t kSdoUploadSegmentedResponse = 0x41;  // scs 2, e = 0, s = 1: size in bytes 4-7
// Download request (ccs 1, e = 1, s = 1, n = 4 - size): 0x2F 1 byte, 0x2B 2, 0x27 3, 0x23 4.
constexpr std::uint8_t sdo_download_cs(int size) noexcept {
  return static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
}
// Upload response (scs 2, e = 1, s = 1): 0x4F, 0x4B, 0x47, 0x43.
constexpr std::uint8_t sdo_upload_response_cs(int size) noexcept {
  return static_cast<std::uint8_t>(0x43 | ((4 - size) << 2));
}
// The byte count of an expedited command specifier with e = s = 1 (else 0).
constexpr int sdo_expedited_size(std::uint8_t cs) noexcept { return (cs & 0x03) == 0x03 ? 4 - ((cs >> 2) & 0x03) : 0; }

// Abort codes (CiA 301 table 22).
inline constexpr std::uint32_t kAbortToggle = 0x05030000, kAbortTimeout = 0x05040000, kAbortCommand = 0x05040001,
                               kAbortUnsupported = 0x06010000, kAbortWriteOnly = 0x06010001,
                               kAbortReadOnly = 0x06010002, kAbortNoObject = 0x06020000,
                               kAbortNotMappable = 0x06040041, kAbortMapLength = 0x06040042,
                               kAbortIncompatible = 0x06040043, kAbortLength = 0x06070010,
                               kAbortLengthHigh = 0x06070012, kAbortLengthLow = 0x06070013, kAbortNoSubIndex = 0x06090011,
                               kAbortValueRange = 0x06090030, kAbortValueHigh = 0x06090031,
                               kAbortGeneral = 0x08000000, kAbortDeviceState = 0x08000022;
constexpr const char* sdo_abort_text(std::uint32_t code) noexcept {
  switch (code) {
    case kAbortToggle: return "toggle bit not alternated";
    case kAbortTimeout: return "SDO protocol timed out";
    case kAbortCommand: return "client/server command specifier not valid or unknown";
    case kAbortUnsupported: return "unsupported access to an object";
    case kAbortWriteOnly: return "attempt to read a write only object";
    case kAbortReadOnly: return "attempt to write a read only object";
    case kAbortNoObject: return "object does not exist in the object dictionary";
    case kAbortLength: return "data type does not match, length of service parameter does not match";
    case kAbortNotMappable: return "object cannot be mapped to the PDO";
    case kAbortMapLength: return "the number and length of the objects to be mapped would exceed the PDO length";
    case kAbortIncompatible: return "general parameter incompatibility";
    case kAbortLengthHigh: return "data type does not match, length of service parameter too high";
    case kAbortLengthLow: return "data type does not match, length of service parameter too low";
    case kAbortNoSubIndex: return "sub-index does not exist";
    case kAbortValueRange: return "invalid value for parameter";
    case kAbortValueHigh: return "value of parameter written too high";
    case kAbortGeneral: return "general error";
    case kAbortDeviceState: return "data cannot be transferred or stored because of the present device state";
  }
  return "unknown abort code";
}

struct Sdo {
  std::uint8_t cs = 0;
  ObjectId object;
  std::uint32_t value = 0;  // data (expedited) or the abort code
};
inline Frame encode_sdo(std::uint32_t id, const Sdo& s) noexcept {
  Frame f = Frame::classic(id, kSdoLen);
  f.data[0] = s.cs;
  put_u16(f.data + 1, s.object.index);
  f.data[3] = s.object.sub;
  put_u32(f.data + 4, s.value);
  return f;
}
inline Sdo decode_sdo(const Frame& f) noexcept {
  return {f.data[0], {get_u16(f.data + 1), f.data[3]}, get_u32(f.data + 4)};
}

// The node of a frame addressed by function code + node (0 when the id is not of that function).
constexpr int node_of(std::uint32_t id, std::uint32_t base) noexcept {
  return id > base && id <= base + 0x7F ? static_cast<int>(id - base) : 0;
}

}  // namespace can
