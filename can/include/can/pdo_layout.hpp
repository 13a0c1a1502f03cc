// The PDO layouts of the drive bus as CiA 301 PDO configurations (communication parameter 0x1400 /
// 0x1800 + mapping 0x1600 / 0x1A00): what the master writes by SDO at start-up and the drive checks.
//
//   feedback_tpdo(n)        TPDO1 on 0x180 + n, synchronous (every SYNC), 12 bytes (CAN FD):
//                           0x6041 statusword, 0x6064 position, 0x2003 velocity (I16), 0x6077 torque,
//                           0x2004 the SYNC's counter, 0x2005 flags  (= FeedbackPdo)
//   shared_command_rpdo(n, N)  RPDO1 on 0x200, event-driven (applied at once), 4 + 4 N bytes (CAN FD,
//                           32 for N = 6 or 7): 0x2002 the SYNC counter, 24 dummy bits, a 32-bit dummy per
//                           slot before node n's, 0x6040 controlword, 0x6071 target torque, a 32-bit dummy
//                           per later slot (= CommandPdo: one frame for all N drives). N + 4 entries of the
//                           drive's 16 and 4 + 4 N bytes of CAN FD's 64: at most kMaxSharedDrives = 12
//                           drives (shared_layout_holds)
//   per_node_command_rpdo(n)  RPDO1 on 0x200 + n, event-driven, 5 bytes (classic): 0x2002, 0x6040, 0x6071
//                           (one frame per drive: more bus time, can/bus_budget.hpp kLayouts)
//   Defaults of the drive (CiA 301's predefined connection set, CiA 402's default mappings where the CST
//   drive has the objects): RPDO1 0x200 + n 0x6040; RPDO2 0x300 + n 0x6040 0x6060 (off); TPDO1 0x180 + n
//   0x6041; TPDO2 0x280 + n 0x6041 0x6061 (off). firmware/README.md has the table.
#pragma once

#include <cstdint>

#include "can/drive_protocol.hpp"

namespace can {

inline constexpr int kMaxPdoEntries = 16;  // mapping sub-indices 1..16 per PDO (CiA 301 allows up to 64)
inline constexpr int kNumPdo = 2;          // RPDO1-2 and TPDO1-2 (0x1400-0x1401, 0x1600-0x1601, ...)
inline constexpr int kMaxPdoBytes = kMaxFdLen;

// Transmission types (CiA 301 0x1400:2 / 0x1800:2).
inline constexpr std::uint8_t kTransSyncMax = 240;         // 1..240: every n-th SYNC (TPDO), 0..240: at SYNC (RPDO)
inline constexpr std::uint8_t kTransEventManufacturer = 0xFE, kTransEventProfile = 0xFF;

struct PdoConfig {
  std::uint32_t cob_id = kCobIdInvalid;
  std::uint8_t type = kTransEventProfile;
  std::uint8_t count = 0;
  std::uint32_t entry[kMaxPdoEntries] = {};
};

// The bytes a mapping fills (bits / 8, rounded up).
constexpr int mapped_bytes(const PdoConfig& p) noexcept {
  int bits = 0;
  for (int i = 0; i < p.count && i < kMaxPdoEntries; ++i) bits += map_bits(p.entry[i]);
  return (bits + 7) / 8;
}

constexpr PdoConfig feedback_tpdo(int node) noexcept {
  PdoConfig p;
  p.cob_id = kIdTpdo1Base + static_cast<std::uint32_t>(node);
  p.type = 1;
  const std::uint32_t e[] = {map_entry(kObjStatusword, 16),      map_entry(kObjPositionActual, 32),
                             map_entry(kObjVelocityCompact, 16), map_entry(kObjTorqueActual, 16),
                             map_entry(kObjFeedbackCounter, 8),  map_entry(kObjFeedbackFlags, 8)};
  for (std::uint32_t x : e) p.entry[p.count++] = x;
  return p;
}
static_assert(mapped_bytes(feedback_tpdo(1)) == kFeedbackLen, "the feedback mapping is FeedbackPdo");

// The shared frame's mapping: 3 header entries, then one per slot (node n's slot takes two).
inline constexpr int kSharedHeaderEntries = 3;
constexpr int shared_command_entries(int drives) noexcept { return kSharedHeaderEntries + drives + 1; }
// Whether one shared command frame can carry `drives` slots: its mapping fits a PDO's entries and its
// bytes a CAN FD frame.
constexpr bool shared_layout_holds(int drives) noexcept {
  return drives >= 1 && shared_command_entries(drives) <= kMaxPdoEntries && command_len(drives) != 0;
}
inline constexpr int kMaxSharedDrives = [] {
  int n = 0;
  while (shared_layout_holds(n + 1)) ++n;
  return n;
}();
static_assert(kMaxSharedDrives == 12 && kMaxSharedDrives <= kMaxDrives, "16 mapping entries hold 12 slots");

constexpr PdoConfig shared_command_rpdo(int node, int drives = kNumDrives) noexcept {
  PdoConfig p;
  p.cob_id = kIdCommand;
  p.type = kTransEventProfile;
  p.entry[p.count++] = map_entry(kObjCommandCounter, 8);
  p.entry[p.count++] = map_entry(kDummyU8, 8);
  p.entry[p.count++] = map_entry(kDummyU16, 16);
  if (!shared_layout_holds(drives)) return p;  // the header only: the master refuses such a bus first
  for (int n = 1; n <= drives; ++n) {
    if (n == node) {
      p.entry[p.count++] = map_entry(kObjControlword, 16);
      p.entry[p.count++] = map_entry(kObjTargetTorque, 16);
    } else {
      p.entry[p.count++] = map_entry(kDummyU32, 32);
    }
  }
  return p;
}
static_assert(mapped_bytes(shared_command_rpdo(1)) == kCommandLen && mapped_bytes(shared_command_rpdo(7)) == kCommandLen,
              "every drive's command mapping covers the whole CommandPdo");
static_assert(mapped_bytes(shared_command_rpdo(6, 6)) == command_mapped_len(6) && command_len(6) == 32,
              "six drives map 28 bytes of a 32-byte frame");
static_assert(shared_command_rpdo(kMaxSharedDrives, kMaxSharedDrives).count == kMaxPdoEntries &&
                  shared_command_rpdo(1, kMaxSharedDrives).count == kMaxPdoEntries &&
                  mapped_bytes(shared_command_rpdo(kMaxSharedDrives, kMaxSharedDrives)) == command_mapped_len(kMaxSharedDrives),
              "the shared mapping fits the drive's mapping objects");

// One RPDO per drive on 0x200 + n: the SYNC counter, controlword, target torque (5 bytes, classic).
constexpr PdoConfig per_node_command_rpdo(int node) noexcept {
  PdoConfig p;
  p.cob_id = 0x200u + static_cast<std::uint32_t>(node);
  p.type = kTransEventProfile;
  p.entry[p.count++] = map_entry(kObjCommandCounter, 8);
  p.entry[p.count++] = map_entry(kObjControlword, 16);
  p.entry[p.count++] = map_entry(kObjTargetTorque, 16);
  return p;
}
inline constexpr int kNodeCommandLen = 5;
static_assert(mapped_bytes(per_node_command_rpdo(1)) == kNodeCommandLen, "the per-node command is 5 bytes");
inline Frame encode_node_command(int node, std::uint8_t sync_counter, const CommandSlot& s) noexcept {
  Frame f = pdo_frame(0x200u + static_cast<std::uint32_t>(node), kNodeCommandLen);
  f.data[0] = sync_counter;
  put_u16(f.data + 1, s.controlword);
  put_u16(f.data + 3, static_cast<std::uint16_t>(s.target_torque));
  return f;
}

// CiA 402-style fixed mappings (a drive that offers only these: firmware DriveConfig::fixed_mapping):
// RPDO1 0x200 + n: 0x6040, 0x6071 (4 bytes); TPDO1 0x180 + n: 0x6041, 0x6064 (6 bytes); TPDO2 0x280 + n:
// 0x606C, 0x6077 (6 bytes); synchronous TPDOs, all classic. No SYNC counter in either direction.
constexpr PdoConfig cia402_rpdo(int node) noexcept {
  PdoConfig p;
  p.cob_id = 0x200u + static_cast<std::uint32_t>(node);
  p.type = kTransEventProfile;
  p.entry[p.count++] = map_entry(kObjControlword, 16);
  p.entry[p.count++] = map_entry(kObjTargetTorque, 16);
  return p;
}
constexpr PdoConfig cia402_tpdo(int i, int node) noexcept {
  PdoConfig p;
  p.cob_id = (i == 0 ? 0x180u : 0x280u) + static_cast<std::uint32_t>(node);
  p.type = 1;
  if (i == 0) {
    p.entry[p.count++] = map_entry(kObjStatusword, 16);
    p.entry[p.count++] = map_entry(kObjPositionActual, 32);
  } else {
    p.entry[p.count++] = map_entry(kObjVelocityActual, 32);
    p.entry[p.count++] = map_entry(kObjTorqueActual, 16);
  }
  return p;
}
inline constexpr std::uint32_t kIdTpdo2Base = 0x280;
inline constexpr int kCia402CommandLen = 4, kCia402FeedbackLen = 6;
static_assert(mapped_bytes(cia402_rpdo(1)) == kCia402CommandLen && mapped_bytes(cia402_tpdo(0, 1)) == kCia402FeedbackLen &&
                  mapped_bytes(cia402_tpdo(1, 1)) == kCia402FeedbackLen,
              "the CiA 402 layout's frame lengths");
inline Frame encode_cia402_command(int node, const CommandSlot& s) noexcept {
  Frame f = pdo_frame(0x200u + static_cast<std::uint32_t>(node), kCia402CommandLen);
  put_u16(f.data, s.controlword);
  put_u16(f.data + 2, static_cast<std::uint16_t>(s.target_torque));
  return f;
}

// The drive's defaults (reset communication restores them).
constexpr PdoConfig default_rpdo(int i, int node) noexcept {
  PdoConfig p;
  p.cob_id = ((i == 0 ? 0x200u : 0x300u) + static_cast<std::uint32_t>(node)) | (i == 0 ? 0u : kCobIdInvalid);
  p.type = kTransEventProfile;
  p.entry[p.count++] = map_entry(kObjControlword, 16);
  if (i == 1) p.entry[p.count++] = map_entry(kObjModeOfOperation, 8);
  return p;
}
constexpr PdoConfig default_tpdo(int i, int node) noexcept {
  PdoConfig p;
  p.cob_id = ((i == 0 ? 0x180u : 0x280u) + static_cast<std::uint32_t>(node)) | (i == 0 ? 0u : kCobIdInvalid);
  p.type = 1;
  p.entry[p.count++] = map_entry(kObjStatusword, 16);
  if (i == 1) p.entry[p.count++] = map_entry(kObjModeDisplay, 8);
  return p;
}

}  // namespace can
