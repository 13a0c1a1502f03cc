#include "firmware/cia402.hpp"

namespace firmware {

State402 apply_command(State402 s, Command402 c, bool fault_present) noexcept {
  switch (s) {
    case State402::SwitchOnDisabled:
      return c == Command402::Shutdown ? State402::ReadyToSwitchOn : s;  // 2
    case State402::ReadyToSwitchOn:
      if (c == Command402::SwitchOn) return State402::SwitchedOn;                  // 3
      if (c == Command402::EnableOperation) return State402::OperationEnabled;     // 3 + 4
      if (c == Command402::QuickStop || c == Command402::DisableVoltage) return State402::SwitchOnDisabled;  // 7
      return s;
    case State402::SwitchedOn:
      if (c == Command402::EnableOperation) return State402::OperationEnabled;     // 4
      if (c == Command402::Shutdown) return State402::ReadyToSwitchOn;             // 6
      if (c == Command402::QuickStop || c == Command402::DisableVoltage) return State402::SwitchOnDisabled;  // 10
      return s;
    case State402::OperationEnabled:
      if (c == Command402::SwitchOn) return State402::SwitchedOn;                  // 5 (disable operation)
      if (c == Command402::Shutdown) return State402::ReadyToSwitchOn;             // 8
      if (c == Command402::DisableVoltage) return State402::SwitchOnDisabled;      // 9
      if (c == Command402::QuickStop) return State402::QuickStopActive;            // 11
      return s;
    case State402::QuickStopActive:
      // Quick stop option code 2: no return to OPERATION_ENABLED (16); disable voltage ends the stop (12).
      return c == Command402::DisableVoltage ? State402::SwitchOnDisabled : s;
    case State402::Fault:
      return c == Command402::FaultReset && !fault_present ? State402::SwitchOnDisabled : s;  // 15
    case State402::NotReadyToSwitchOn:
    case State402::FaultReactionActive:
    case State402::Unknown:
      return s;
  }
  return s;
}

Command402 PowerStateMachine::controlword(std::uint16_t cw, bool fault_present) noexcept {
  const Command402 c = can::decode_command(cw, last_cw_);
  last_cw_ = cw;
  state_ = apply_command(state_, c, fault_present);
  return c;
}

void PowerStateMachine::fault() noexcept {
  if (state_ != State402::Fault && state_ != State402::FaultReactionActive) state_ = State402::FaultReactionActive;
}

void PowerStateMachine::reaction_complete() noexcept {
  if (state_ == State402::FaultReactionActive) state_ = State402::Fault;
  else if (state_ == State402::QuickStopActive) state_ = State402::SwitchOnDisabled;
}

}  // namespace firmware
