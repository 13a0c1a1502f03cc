// One joint's drive firmware: a CANopen (CiA 301) slave with the CiA 402 drive profile in cyclic
// synchronous torque mode, as it would run on the drive's MCU (no heap, no exceptions, no RTTI, fixed
// sizes; the HAL is firmware/hal.hpp). The MCU's CAN receive interrupt (or main loop) calls
// process_frames(), its control-rate timer calls poll() (the encoder's velocity, the watchdog, the stop,
// the torque output, the heartbeat; a fixed rate: the velocity is a difference over it):
//   NMT       boot-up message, PRE_OPERATIONAL <-> OPERATIONAL <-> STOPPED, reset node / communication
//   SDO       expedited upload/download of the object dictionary (object_dictionary.cpp), abort codes
//   SYNC      in OPERATIONAL: the feedback TPDO (0x180 + node: statusword, position, velocity, torque,
//             the SYNC's counter, flags) is sent at once, sampled at the SYNC
//   RPDO      the shared command frame 0x200: this node's slot (controlword, target torque); accepted
//             when it answers the last SYNC (its counter), otherwise counted late and ignored
//   CiA 402   the power state machine (cia402.hpp) driven by the controlword; torque only in
//             OPERATION_ENABLED: target clamped to max torque 0x6072 (flagged), slew-limited by the torque
//             slope 0x6087; an invalid target (-32768) is never applied (flagged, the damped stop instead)
//   stop      QUICK_STOP_ACTIVE and FAULT_REACTION_ACTIVE: the torque held at the stop plus the damped
//             hold -D v (safety/damped_hold.hpp, D = 0x2001), until the joint is still (or a time-out),
//             then the brake: SWITCH_ON_DISABLED (option code 2) or FAULT
//   watchdog  in OPERATION_ENABLED, no SYNC or no accepted command for 0x2000 periods of 0x1006: fault
//             (EMCY 0x8100 SYNC lost or 0x8250 RPDO timeout), the damped stop, FAULT
//   heartbeat every 0x1017 ms (the first one staggered by the node ID, one period apart per node)
//   EMCY      on every fault (code, error register, state, SYNC counter, detail) and 0x0000 on reset
#pragma once

#include <can/drive_protocol.hpp>
#include <cstdint>

#include "firmware/cia402.hpp"
#include "firmware/hal.hpp"

namespace firmware {

// The drive's factory settings ("EEPROM"); the communication objects' defaults.
struct DriveConfig {
  std::uint8_t node = 1;
  double rated_torque_nm = 40.0;            // 0x6076: the motor at the joint (= the URDF effort limit)
  std::uint32_t cycle_period_us = 1000;     // 0x1006 default
  std::uint16_t heartbeat_ms = 100;         // 0x1017 default (0 = off)
  std::uint8_t watchdog_cycles = 3;         // 0x2000 default
  double quick_stop_damping = 10.0;         // 0x2001 default, N m s / rad
  std::uint32_t torque_slope = 30'000'000;  // 0x6087 default, torque units per s (full scale in 1 ms)
  double stop_velocity = 0.02;              // rad/s: below it for stop_still_us, the stop is complete
  std::uint32_t stop_still_us = 20'000;
  std::uint32_t stop_timeout_us = 500'000;  // the brake engages after this long in any case
  double velocity_cutoff_hz = 300.0;        // the encoder velocity's low-pass
};

struct DriveCounters {
  std::uint32_t syncs = 0, commands = 0, tpdo_sent = 0, heartbeats_sent = 0, emcy_sent = 0;
  std::uint32_t malformed = 0;        // a frame for this node with the wrong length or form
  std::uint32_t late_commands = 0;    // a command for another SYNC than the last one (ignored)
  std::uint32_t invalid_commands = 0; // target torque -32768 (never applied)
  std::uint32_t clamped_commands = 0; // |target| > max torque (clamped)
  std::uint32_t slew_limited = 0;     // outputs the torque slope limited
  std::uint32_t watchdog_trips = 0, quick_stops = 0, faults = 0, fault_resets = 0;
  std::uint32_t sdo_requests = 0, sdo_aborts = 0, nmt_commands = 0, tx_errors = 0;
};

// A watchdog trip as it happened (for the reports: how fast the drive stopped after the last command).
struct WatchdogEvent {
  std::uint32_t at_us = 0;
  std::uint32_t since_command_us = 0;  // time from the last accepted command to the trip
  std::uint16_t code = 0;
};

class Drive {
 public:
  Drive(const DriveConfig& c, const Hal& hal) noexcept;

  // Power-up: initialisation, the boot-up message, PRE_OPERATIONAL, SWITCH_ON_DISABLED.
  void start() noexcept;
  // Reads and handles every pending frame.
  void process_frames() noexcept;
  void on_frame(const can::Frame& f) noexcept;
  // The control tick (fixed rate): velocity, watchdog, stop, torque output, heartbeat.
  void poll() noexcept;

  // Fault injection (iiwa-drive-sim --fault): a transmitter that goes silent, an internal fault
  // (e.g. over-temperature); persistent faults cannot be reset.
  void set_silent(bool silent) noexcept { silent_ = silent; }
  void raise_fault(std::uint16_t code, std::uint8_t error_register, bool persistent) noexcept;

  State402 state() const noexcept { return psm_.state(); }
  can::NmtState nmt_state() const noexcept { return nmt_; }
  std::uint16_t statusword() const noexcept;
  const DriveCounters& counters() const noexcept { return counters_; }
  const WatchdogEvent& last_watchdog() const noexcept { return watchdog_event_; }
  std::uint16_t error_code() const noexcept { return error_code_; }
  std::uint8_t node() const noexcept { return cfg_.node; }
  double torque_out() const noexcept { return out_nm_; }
  double velocity() const noexcept { return velocity_; }
  bool brake_engaged() const noexcept { return !psm_.power_enabled(); }
  double torque_lsb() const noexcept { return lsb_; }

 private:
  // object_dictionary.cpp: the SDO server.
  void on_sdo(const can::Frame& f) noexcept;
  std::uint32_t od_read(can::ObjectId o, int& size, std::uint32_t& value) const noexcept;  // 0 or abort
  std::uint32_t od_write(can::ObjectId o, int size, std::uint32_t value) noexcept;

  void on_nmt(const can::Frame& f) noexcept;
  void on_sync(const can::Frame& f, std::uint32_t now) noexcept;
  void on_command(const can::Frame& f, std::uint32_t now) noexcept;
  void apply_controlword(std::uint16_t cw) noexcept;
  void reset_communication() noexcept;
  void check_watchdog(std::uint32_t now) noexcept;
  void update_stop(std::uint32_t now) noexcept;
  void update_output(std::uint32_t now) noexcept;
  void heartbeat(std::uint32_t now) noexcept;
  void measure(std::uint32_t now) noexcept;
  void fault(std::uint16_t code, std::uint8_t error_register, std::uint16_t detail) noexcept;
  void emcy(std::uint16_t code, std::uint16_t detail) noexcept;
  void send(const can::Frame& f) noexcept;

  DriveConfig cfg_;
  Hal hal_;
  double lsb_;
  PowerStateMachine psm_;
  can::NmtState nmt_ = can::NmtState::BootUp;
  // communication objects (0x1006, 0x1017, 0x2000) and drive parameters
  std::uint32_t cycle_us_;
  std::uint16_t heartbeat_ms_;
  std::uint8_t watchdog_cycles_;
  std::uint32_t damping_mnms_;
  std::uint16_t max_torque_ = can::kTorqueFullScale;
  std::uint32_t slope_;
  std::int8_t mode_ = 0;
  std::int16_t quick_stop_option_ = can::kQuickStopOptionStopThenDisable;
  // cyclic state
  std::uint8_t last_sync_counter_ = 0;
  std::uint32_t last_sync_us_ = 0, last_cmd_us_ = 0, next_hb_us_ = 0, last_out_us_ = 0;
  bool have_sync_ = false, have_cmd_ = false;
  std::int16_t target_raw_ = 0;
  double out_nm_ = 0.0, hold_nm_ = 0.0;
  std::uint8_t flags_ = 0;
  // stop
  std::uint32_t stop_start_us_ = 0, still_since_us_ = 0;
  bool stopping_ = false, still_ = false;
  // measurement
  std::int32_t counts_ = 0, prev_counts_ = 0;
  std::uint32_t prev_meas_us_ = 0;
  bool have_meas_ = false;
  double velocity_ = 0.0;
  // faults
  std::uint16_t error_code_ = 0;
  std::uint8_t error_register_ = 0;
  bool fault_persistent_ = false, silent_ = false;
  DriveCounters counters_;
  WatchdogEvent watchdog_event_;
};

}  // namespace firmware
