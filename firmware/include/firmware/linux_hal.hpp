// The Linux HAL of the firmware: the microsecond clock from CLOCK_MONOTONIC (truncated to the MCU's
// wrapping 32 bits). The CAN part is canbus::SocketCanPort (can/socketcan.hpp), one socket per drive
// with the kernel filtering what this node listens to (drive_filters).
#pragma once

#include <can/drive_protocol.hpp>
#include <can/socketcan.hpp>
#include <ctime>

#include "firmware/hal.hpp"

namespace fw {

class LinuxClock final : public Clock {
 public:
  std::uint32_t micros() noexcept override {
    timespec ts{};
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return static_cast<std::uint32_t>(static_cast<std::uint64_t>(ts.tv_sec) * 1'000'000u +
                                      static_cast<std::uint64_t>(ts.tv_nsec) / 1000u);
  }
};

// What a drive listens to: NMT, SYNC, the command PDO and its own SDO requests.
inline constexpr int kDriveFilterCount = 4;
inline void drive_filters(int node, canbus::Filter (&f)[kDriveFilterCount]) noexcept {
  f[0] = {canbus::kIdNmt, 0x7FF};
  f[1] = {canbus::kIdSync, 0x7FF};
  f[2] = {canbus::kIdCommand, 0x7FF};
  f[3] = {canbus::kIdSdoRxBase + static_cast<std::uint32_t>(node), 0x7FF};
}

}  // namespace fw
