// The bus-load budget of the drive bus: frame lengths in bits with worst-case bit stuffing (ISO
// 11898-1:2015), the time each frame occupies the bus at the chosen bit rates, and the frames of one
// control cycle (can/drive_protocol.hpp's layout). constexpr: tests/can/test_bus_budget.cpp checks the
// cycle against the limit, so a layout change that overflows the bus fails the test (and the table in
// the README comes from `iiwa-drive-sim --print-budget`).
//
// Classic CAN, 11-bit identifier, n data bytes: 44 + 8n fixed-form bits plus 3 bits of intermission,
// stuffing over the 34 + 8n bits from SOF to the end of the CRC: worst case floor((34 + 8n - 1) / 4),
//   bits = 8n + 47 + floor((34 + 8n - 1) / 4)        (n = 8: 135 bits)
// CAN FD, 11-bit identifier (FBFF), n data bytes, bit rate switch at BRS and back at the CRC delimiter:
//   nominal phase: SOF, ID 11, RRS, IDE, FDF, res, BRS = 17 bits, + 4 worst-case stuff bits in them,
//                  ACK slot, ACK delimiter, EOF 7, intermission 3 = 12 bits            -> 33 bits
//   data phase:    ESI, DLC 4, data 8n, the remaining dynamic stuff bits of the 22 + 8n bits from SOF to
//                  the data field's end (worst case floor((22 + 8n - 1) / 4) - 4), stuff count 4,
//                  CRC 17 (n <= 16) or 21 (n > 16) with its fixed stuff bits (6 or 7), CRC delimiter 1.
// The CRC delimiter is counted at the data rate (the switch back happens at its sample point), a bit
// that lies partly in both phases at the slower rate where it matters (BRS) is counted nominal.
#pragma once

#include <array>

#include "can/drive_protocol.hpp"

namespace can {

struct BitRates {
  double nominal_bps = 1e6;
  double data_bps = 8e6;
};
// The drive bus: 1 Mbit/s arbitration, 8 Mbit/s data (CAN SIC transceivers, a bus inside one arm).
inline constexpr BitRates kBusRates{1e6, 8e6};
inline constexpr double kMaxBusLoad = 0.60;  // of the control period, worst-case stuffing

struct FrameBits {
  int nominal = 0;  // bits at the nominal (arbitration) rate
  int data = 0;     // bits at the data rate (0 for classic)
};

constexpr FrameBits classic_frame_bits(int n) noexcept {
  return {8 * n + 47 + (34 + 8 * n - 1) / 4, 0};
}
constexpr FrameBits fd_frame_bits(int n, bool brs = true) noexcept {
  const int arbitration_stuff = (17 - 1) / 4;
  const int stuff_total = (22 + 8 * n - 1) / 4;
  const int crc = n <= 16 ? 17 + 6 : 21 + 7;
  const int nominal = 17 + arbitration_stuff + 12;
  const int data = 1 + 4 + 8 * n + (stuff_total - arbitration_stuff) + 4 + crc + 1;
  return brs ? FrameBits{nominal, data} : FrameBits{nominal + data, 0};
}
constexpr double frame_time_s(FrameBits b, BitRates r = kBusRates) noexcept {
  return b.nominal / r.nominal_bps + b.data / r.data_bps;
}
// The bus time of one frame as the drive bus sends it (FD with BRS when f.fd && BRS, else classic).
constexpr double frame_time_s(const Frame& f, BitRates r = kBusRates) noexcept {
  return frame_time_s(f.fd ? fd_frame_bits(f.len, (f.flags & kFlagBrs) != 0) : classic_frame_bits(f.len), r);
}

// The frames on the bus in one control period of a bus of N drives, worst case: the cyclic traffic
// (SYNC, the N feedback TPDOs, the command frame of command_len(N) bytes) and the heartbeats (each drive
// sends its own in its SYNC slot, node n at the counters = n mod 8: at most one per period up to eight
// drives, ceil(N / 8) beyond, when the heartbeat time is at least 8 periods; bus_load_budget: any). The
// services of at most 8 bytes are classic frames (CiA 301, for classic masters), the PDOs CAN FD.
// kCycleFrames, kLayouts: the iiwa's seven drives.
struct CycleFrame {
  const char* name = "";
  int len = 0;
  int per_cycle = 0;
  bool fd = false;
};
inline constexpr int kHeartbeatSlots = 8;  // the SYNC slots of the heartbeats (firmware/src/drive.cpp)
constexpr int heartbeats_per_period(int drives) noexcept { return (drives + kHeartbeatSlots - 1) / kHeartbeatSlots; }
// The heartbeats in one period of `period_s` when every drive sends one each `heartbeat_ms` (0: none). The
// firmware's rule: in the SYNC slots when the heartbeat time is at least kHeartbeatSlots periods (the
// count above), else whenever one is due, so at worst every drive's in the same period, each
// ceil(period / heartbeat time) times.
constexpr int heartbeats_per_period(int drives, double period_s, int heartbeat_ms) noexcept {
  if (heartbeat_ms <= 0) return 0;
  const long long period_us = static_cast<long long>(period_s * 1e6 + 0.5), heartbeat_us = 1000LL * heartbeat_ms;
  if (heartbeat_us >= kHeartbeatSlots * period_us) return heartbeats_per_period(drives);
  return drives * static_cast<int>((period_us + heartbeat_us - 1) / heartbeat_us);
}
constexpr std::array<CycleFrame, 4> cycle_frames(int drives, int heartbeats) noexcept {
  const int command = command_len(drives);
  return {{
      {"SYNC 0x080 (classic)", kSyncLen, 1, false},
      {"TPDO1 feedback 0x180 + n", kFeedbackLen, drives, true},
      {"RPDO1 command 0x200", command, 1, command > kMaxClassicLen},
      {"heartbeat 0x700 + n (classic; in its SYNC slot: at most one per period per 8 drives)", kHeartbeatLen,
       heartbeats, false},
  }};
}
// The period of at most one heartbeat per 8 drives (the heartbeat time at least 8 periods: 1 kHz).
constexpr std::array<CycleFrame, 4> cycle_frames(int drives) noexcept {
  return cycle_frames(drives, heartbeats_per_period(drives));
}
inline constexpr std::array<CycleFrame, 4> kCycleFrames = cycle_frames(kNumDrives);
// An EMCY (classic, 8 bytes) is an event, not cyclic traffic: a period that carries one is counted apart.
inline constexpr CycleFrame kEmcyFrame{"EMCY 0x080 + n (classic; an event)", kEmcyLen, 1, false};

constexpr double frame_time_s(const CycleFrame& f, BitRates r = kBusRates) noexcept {
  return f.per_cycle * frame_time_s(f.fd ? fd_frame_bits(f.len) : classic_frame_bits(f.len), r);
}
constexpr double cycle_bus_time_s(const std::array<CycleFrame, 4>& frames, BitRates r = kBusRates) noexcept {
  double t = 0.0;
  for (const CycleFrame& f : frames) t += frame_time_s(f, r);
  return t;
}
constexpr double cycle_bus_time_s(int drives, BitRates r = kBusRates) noexcept {
  return cycle_bus_time_s(cycle_frames(drives), r);
}
constexpr double cycle_bus_time_s(BitRates r = kBusRates) noexcept { return cycle_bus_time_s(kNumDrives, r); }
constexpr double cycle_bus_load(double period_s, int drives, BitRates r = kBusRates) noexcept {
  return cycle_bus_time_s(drives, r) / period_s;
}
constexpr double cycle_bus_load(double period_s, BitRates r = kBusRates) noexcept {
  return cycle_bus_load(period_s, kNumDrives, r);
}
// The worst-case load of one period of `period_s` on a bus of `drives` drives whose heartbeat time is
// `heartbeat_ms` (the master's report: any control period).
constexpr double bus_load_budget(double period_s, int drives, int heartbeat_ms, BitRates r = kBusRates) noexcept {
  return cycle_bus_time_s(cycle_frames(drives, heartbeats_per_period(drives, period_s, heartbeat_ms)), r) / period_s;
}
// The load of a period in which one EMCY is sent as well.
constexpr double cycle_bus_load_with_emcy(double period_s, int drives, BitRates r = kBusRates) noexcept {
  return (cycle_bus_time_s(drives, r) + frame_time_s(kEmcyFrame, r)) / period_s;
}
constexpr double cycle_bus_load_with_emcy(double period_s, BitRates r = kBusRates) noexcept {
  return cycle_bus_load_with_emcy(period_s, kNumDrives, r);
}

// Every layout the master can be asked for (can/pdo_layout.hpp), per period: SYNC, the PDOs, the heartbeats.
//   shared     RPDO1 = one command frame for all drives (FD), TPDO1 = the 12-byte feedback (FD)
//   per_node   RPDO1 0x200 + n per drive (0x2002, 0x6040, 0x6071: 5 bytes, classic), the same feedback
//   cia402     a drive with only CiA 402-style fixed mappings: RPDO1 0x6040 + 0x6071 (4 bytes), TPDO1
//              0x6041 + 0x6064 (6 bytes), TPDO2 0x606C + 0x6077 (6 bytes), all classic
struct LayoutBudget {
  const char* name;
  std::array<CycleFrame, 5> frames;
  int count;
};
constexpr std::array<LayoutBudget, 3> layouts(int drives) noexcept {
  const std::array<CycleFrame, 4> c = cycle_frames(drives);
  return {{
      {"shared", {{c[0], c[1], c[2], c[3], {}}}, 4},
      {"per_node", {{c[0], c[1], {"RPDO1 command 0x200 + n (classic)", 5, drives, false}, c[3], {}}}, 4},
      {"cia402",
       {{c[0], {"RPDO1 0x6040 0x6071 (classic)", 4, drives, false}, {"TPDO1 0x6041 0x6064 (classic)", 6, drives, false},
         {"TPDO2 0x606C 0x6077 (classic)", 6, drives, false}, c[3]}},
       5},
  }};
}
inline constexpr std::array<LayoutBudget, 3> kLayouts = layouts(kNumDrives);
constexpr double layout_bus_time_s(const LayoutBudget& l, BitRates r = kBusRates) noexcept {
  double t = 0.0;
  for (int i = 0; i < l.count; ++i) t += frame_time_s(l.frames[static_cast<std::size_t>(i)], r);
  return t;
}
// The highest control rate (Hz) at which the layout stays within kMaxBusLoad.
constexpr double layout_max_rate_hz(const LayoutBudget& l, BitRates r = kBusRates) noexcept {
  return kMaxBusLoad / layout_bus_time_s(l, r);
}

// The same traffic on classic CAN at 1 Mbit/s: the 12-byte feedback and the command need 2 and
// ceil((4 + 4 N) / 8) classic frames (8 bytes each: 4 for N = 6 or 7), so one period carries SYNC + 2 N
// feedback + the command's frames + heartbeat + EMCY.
constexpr int classic_command_frames(int drives) noexcept { return (command_mapped_len(drives) + 7) / 8; }
constexpr double classic_cycle_bus_time_s(double nominal_bps = 1e6, int drives = kNumDrives) noexcept {
  const double c8 = classic_frame_bits(8).nominal / nominal_bps;
  return classic_frame_bits(1).nominal / nominal_bps * 2 + (2 * drives + classic_command_frames(drives)) * c8 + c8;
}

}  // namespace can
