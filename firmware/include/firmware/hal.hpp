// The drive firmware's hardware abstraction: what one joint's drive MCU has.
//   CAN     can::Port (can/frame.hpp): the CAN FD controller (send, non-blocking receive)
//   clock   a free-running 32-bit microsecond counter (wraps after 71 minutes: compare differences)
//   motor   torque out (the current loop's setpoint, N m at the joint), the holding brake, the
//           joint encoder in (counts, can::kCountsPerRev per revolution)
// Implementations: the Linux SocketCAN port (can/socketcan.hpp) with LinuxClock (linux_hal.hpp), the
// simulated motor (sim_motor.hpp) of iiwa-drive-sim, and the tests' fakes. No allocation, no exceptions.
#pragma once

#include <can/frame.hpp>
#include <cstdint>

namespace firmware {

class Clock {
 public:
  virtual std::uint32_t micros() noexcept = 0;

 protected:
  ~Clock() = default;
};

struct EncoderReading {
  std::int32_t counts = 0;
  bool ok = true;  // false: encoder error (the drive faults)
};

class Motor {
 public:
  virtual void set_torque(double nm) noexcept = 0;       // applied until the next call
  virtual void set_brake(bool engaged) noexcept = 0;     // engaged: the joint is held mechanically
  virtual EncoderReading read_encoder() noexcept = 0;

 protected:
  ~Motor() = default;
};

struct Hal {
  can::Port& can;
  Clock& clock;
  Motor& motor;
};

// Microseconds from `from` to `to` on the wrapping 32-bit clock (valid for spans < 35 minutes).
inline std::int32_t elapsed_us(std::uint32_t from, std::uint32_t to) noexcept {
  return static_cast<std::int32_t>(to - from);
}

}  // namespace firmware
