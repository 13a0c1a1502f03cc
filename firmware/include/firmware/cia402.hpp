// The CiA 402 power state machine of one drive (CiA 402-2, "device control"), driven by the controlword
// (can::decode_command) and by the drive's own events (a fault, the end of a stop):
//
//   Start -0-> NOT_READY_TO_SWITCH_ON -1-> SWITCH_ON_DISABLED <-7,9,10,12,15-
//   SWITCH_ON_DISABLED  -2 shutdown->        READY_TO_SWITCH_ON
//   READY_TO_SWITCH_ON  -3 switch on->       SWITCHED_ON   (enable operation: 3 then 4)
//   SWITCHED_ON         -4 enable op->       OPERATION_ENABLED
//   OPERATION_ENABLED   -5 disable op-> SWITCHED_ON, -8 shutdown-> READY_TO_SWITCH_ON,
//                       -9 disable voltage-> SWITCH_ON_DISABLED, -11 quick stop-> QUICK_STOP_ACTIVE
//   SWITCHED_ON         -6 shutdown-> READY_TO_SWITCH_ON, -10 quick stop/disable voltage-> SWITCH_ON_DISABLED
//   READY_TO_SWITCH_ON  -7 quick stop/disable voltage-> SWITCH_ON_DISABLED
//   QUICK_STOP_ACTIVE   -12 stop complete (quick stop option code 2) or disable voltage-> SWITCH_ON_DISABLED
//   any                 -13 fault-> FAULT_REACTION_ACTIVE -14 reaction complete-> FAULT
//   FAULT               -15 fault reset (rising edge of bit 7, the fault gone)-> SWITCH_ON_DISABLED
// Torque is applied in OPERATION_ENABLED; QUICK_STOP_ACTIVE and FAULT_REACTION_ACTIVE run the damped
// stop; in every other state the power stage is off and the brake holds.
#pragma once

#include <can/drive_protocol.hpp>
#include <cstdint>

namespace firmware {

using can::Command402;
using can::State402;

// The state after a controlword command (CiA 402 transitions 2-12, 15); unchanged if the command does
// not apply in that state. fault_present blocks the fault reset (15).
State402 apply_command(State402 s, Command402 c, bool fault_present) noexcept;

class PowerStateMachine {
 public:
  State402 state() const noexcept { return state_; }
  // Transitions 0 and 1: initialisation done.
  void initialised() noexcept {
    if (state_ == State402::NotReadyToSwitchOn) state_ = State402::SwitchOnDisabled;
  }
  // A controlword; returns the command it carried.
  Command402 controlword(std::uint16_t cw, bool fault_present) noexcept;
  void fault() noexcept;                 // 13
  void reaction_complete() noexcept;     // 14 (from FAULT_REACTION_ACTIVE), 12 (from QUICK_STOP_ACTIVE)
  void reset() noexcept {                // power-up
    state_ = State402::NotReadyToSwitchOn;
    last_cw_ = 0;
  }
  bool power_enabled() const noexcept {  // the motor may carry torque
    return state_ == State402::OperationEnabled || state_ == State402::QuickStopActive ||
           state_ == State402::FaultReactionActive;
  }
  std::uint16_t last_controlword() const noexcept { return last_cw_; }

 private:
  State402 state_ = State402::NotReadyToSwitchOn;
  std::uint16_t last_cw_ = 0;
};

}  // namespace firmware
