// The CAN frame and the port: what both sides of the drive bus see of a CAN (FD) controller.
//
// can::Frame is a CAN FD or classic CAN frame as SocketCAN carries it (struct canfd_frame /
// can_frame), without the Linux headers, so that the drive firmware (firmware/) and the controller's
// bus master (loop/can_transport) use one type. can::Port is the one interface to a controller:
// the Linux SocketCAN port (can/socketcan.hpp), the in-process fake bus of the tests
// (tests/can/fake_bus.hpp), a microcontroller's CAN peripheral. Header-only, no allocation, usable with
// -fno-exceptions -fno-rtti.
#pragma once

#include <cstdint>
#include <cstring>

namespace can {

inline constexpr int kMaxClassicLen = 8;
inline constexpr int kMaxFdLen = 64;

// CAN FD flags as in <linux/can.h> (the low nibble candump prints after "##").
inline constexpr std::uint8_t kFlagBrs = 0x01;  // bit rate switch: the data phase at the data bit rate
inline constexpr std::uint8_t kFlagEsi = 0x02;  // error state indicator of the transmitter
inline constexpr std::uint8_t kFlagFdf = 0x04;  // Linux >= 6.0 marks every CAN FD frame it delivers

// The CAN FD data lengths (DLC 0..15 -> 0..8, 12, 16, 20, 24, 32, 48, 64 bytes).
constexpr bool valid_fd_length(int len) noexcept {
  return (len >= 0 && len <= 8) || len == 12 || len == 16 || len == 20 || len == 24 || len == 32 || len == 48 ||
         len == 64;
}

struct Frame {
  std::uint32_t id = 0;       // 11-bit (or 29-bit when eff) identifier; the error class when error
  std::uint8_t len = 0;       // payload bytes
  std::uint8_t flags = 0;     // kFlagBrs | kFlagEsi | kFlagFdf (CAN FD only; the low nibble)
  bool fd = false;            // a CAN FD frame (FDF)
  bool eff = false;           // 29-bit identifier
  bool rtr = false;           // remote request (classic only)
  bool error = false;         // an error frame of the controller (SocketCAN CAN_ERR_FLAG); id = class
  std::uint8_t data[kMaxFdLen] = {};
  std::int64_t t_ns = 0;      // CLOCK_REALTIME of the frame on the bus (receive / send), for the log

  // A CAN FD frame with bit rate switch (what the drive bus uses for every frame).
  static Frame fd_brs(std::uint32_t id, std::uint8_t len) noexcept {
    Frame f;
    f.id = id;
    f.len = len;
    f.fd = true;
    f.flags = kFlagBrs;
    return f;
  }
  static Frame classic(std::uint32_t id, std::uint8_t len) noexcept {
    Frame f;
    f.id = id;
    f.len = len;
    return f;
  }
  bool operator==(const Frame& o) const noexcept {
    return id == o.id && len == o.len && fd == o.fd && eff == o.eff && rtr == o.rtr && error == o.error &&
           (fd ? (flags & 0x03) == (o.flags & 0x03) : true) && std::memcmp(data, o.data, len) == 0;
  }
};

// Error classes of an error frame (id), as <linux/can/error.h>: the ones the bus master acts on.
inline constexpr std::uint32_t kErrCrtl = 0x00000004;    // controller problems (data[1])
inline constexpr std::uint32_t kErrBusOff = 0x00000040;  // bus-off
inline constexpr std::uint32_t kErrRestarted = 0x00000100;
inline constexpr std::uint8_t kErrCrtlRxPassive = 0x10, kErrCrtlTxPassive = 0x20;

enum class PortStatus : std::uint8_t { Ok, Empty, Error };

// One CAN controller. Everything is noexcept and allocation-free.
class Port {
 public:
  // Queues a frame for transmission. Error: the controller refused it (buffer full, bus-off, down).
  virtual PortStatus send(const Frame& f) noexcept = 0;
  // Non-blocking: a received frame (Ok), nothing (Empty) or Error.
  virtual PortStatus receive(Frame& f) noexcept = 0;
  // Blocks until a frame can be read or the port's clock reaches until_ns; true if one is readable.
  virtual bool wait(std::int64_t until_ns) noexcept = 0;
  // The port's monotonic clock in ns (CLOCK_MONOTONIC; a test's fake bus has its own).
  virtual std::int64_t now_ns() const noexcept = 0;

 protected:
  ~Port() = default;  // not deleted through the interface (no operator delete in the firmware)
};

}  // namespace can
