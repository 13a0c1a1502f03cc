// The Linux SocketCAN port: a CAN_RAW socket bound to one interface (can0, vcan0), CAN FD frames enabled
// (CAN_RAW_FD_FRAMES; the interface must have the FD MTU, 72), optional receive filters (CAN_RAW_FILTER,
// the kernel drops what a node does not listen to) and error frames (CAN_RAW_ERR_FILTER = CAN_ERR_MASK:
// bus-off, error passive, ... arrive as Frame::error). Non-blocking; wait() is ppoll() on the socket up
// to an absolute CLOCK_MONOTONIC time. Both sides of the drive bus use it: the controller's bus master
// and the firmware's Linux HAL (iiwa-drive-sim). No exceptions, no allocation; errors are errno values
// with a message in a fixed buffer.
#pragma once

#include <cstdint>

#include "can/frame.hpp"

namespace can {

struct Filter {
  std::uint32_t id = 0;
  std::uint32_t mask = 0x7FF;
};

class SocketCanPort final : public Port {
 public:
  SocketCanPort() = default;
  SocketCanPort(const SocketCanPort&) = delete;
  SocketCanPort& operator=(const SocketCanPort&) = delete;
  ~SocketCanPort() { close(); }

  // Opens and binds; false with error() naming the step and the interface.
  bool open(const char* ifname, const Filter* filters = nullptr, int num_filters = 0,
            bool error_frames = false) noexcept;
  void close() noexcept;
  bool is_open() const noexcept { return fd_ >= 0; }
  int fd() const noexcept { return fd_; }

  PortStatus send(const Frame& f) noexcept override;
  PortStatus receive(Frame& f) noexcept override;
  bool wait(std::int64_t until_ns) noexcept override;
  std::int64_t now_ns() const noexcept override;

  int last_errno() const noexcept { return errno_; }
  const char* error() const noexcept { return error_; }
  const char* ifname() const noexcept { return ifname_; }

 private:
  bool fail(const char* what) noexcept;

  int fd_ = -1;
  int errno_ = 0;
  char ifname_[16] = {};
  char error_[160] = {};
};

// True if this kernel offers SocketCAN (socket(PF_CAN, SOCK_RAW, CAN_RAW) succeeds).
bool socketcan_available() noexcept;

}  // namespace can
