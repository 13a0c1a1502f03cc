// The Linux HAL of the firmware: the microsecond clock from CLOCK_MONOTONIC (truncated to the MCU's
// wrapping 32 bits). The CAN part is can::SocketCanPort (can/socketcan.hpp), one socket per drive
// with the kernel filtering what this node listens to (drive_filters).
#pragma once

#include <can/drive_protocol.hpp>
#include <can/socketcan.hpp>
#include <ctime>

#include "firmware/hal.hpp"

namespace firmware {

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
inline void drive_filters(int node, can::Filter (&f)[kDriveFilterCount]) noexcept {
  f[0] = {can::kIdNmt, 0x7FF};
  f[1] = {can::kIdSync, 0x7FF};
  f[2] = {can::kIdCommand, 0x7FF};
  f[3] = {can::kIdSdoRxBase + static_cast<std::uint32_t>(node), 0x7FF};
}

}  // namespace firmware
