// The FRI versions we speak, as a runtime parameter of both sessions and the codec. The layouts
// are in fri/proto/fri_<version>.proto; what differs:
//   1.15  bare message; monitorData.commandedJointPosition (tag 3), echoed by KUKA's 1.x client
//         while monitoring; 3x4-matrix transformations; client command modes 0..3.
//   2.5   bare message; no commandedJointPosition; quaternion transformations, Cartesian poses
//         and redundancy information; client command mode CARTESIAN_POSE (4).
//   2.7   2.5 plus monitorData.externalForce (tag 6), without the end-of-message block (tag 15);
//         every datagram framed: LE fixed32 length L, L message bytes, LE fixed32 CRC-32 (zlib).
// One option value for both programs: "1.15|2.5|2.7" (kVersionChoices).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace fri {

enum class Version : std::uint8_t { V1_15 = 0, V2_5 = 1, V2_7 = 2 };
inline constexpr std::size_t kNumVersions = 3;
inline constexpr Version kAllVersions[kNumVersions] = {Version::V1_15, Version::V2_5, Version::V2_7};
inline constexpr const char* kVersionChoices = "1.15|2.5|2.7";

// "1.15", "2.5" or "2.7" (exactly); false (out unchanged) for anything else.
bool parse_version(std::string_view text, Version& out) noexcept;
const char* to_string(Version v) noexcept;  // "1.15", "2.5", "2.7"

// Version features, one place for every decision that depends on the version.
constexpr bool is_framed(Version v) noexcept { return v == Version::V2_7; }
constexpr bool has_commanded_joint_position(Version v) noexcept { return v == Version::V1_15; }
constexpr bool has_external_force(Version v) noexcept { return v == Version::V2_7; }
constexpr bool has_quaternion_transformations(Version v) noexcept { return v != Version::V1_15; }
constexpr int max_client_command_mode(Version v) noexcept { return v == Version::V1_15 ? 3 : 4; }

}  // namespace fri
