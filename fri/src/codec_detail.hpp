// Internal interface between the version dispatcher (codec.cpp) and the three layout codecs
// (codec_1_15.cpp, codec_2_5.cpp, codec_2_7.cpp, all instances of codec_layout.hpp). A layout
// codec works on the bare protobuf message; framing is the dispatcher's job.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

#include "fri/codec.hpp"

namespace fri::detail {

struct LayoutCodec {
  // budget: the largest message allowed (datagram limit minus framing); out may be smaller.
  EncodeStatus (*encode_monitoring)(const MonitoringData& in, std::span<std::uint8_t> out, std::size_t budget,
                                    std::size_t& len) noexcept;
  DecodeStatus (*decode_monitoring)(std::span<const std::uint8_t> in, MonitoringData& out) noexcept;
  EncodeStatus (*encode_command)(const CommandData& in, std::span<std::uint8_t> out, std::size_t budget,
                                 std::size_t& len) noexcept;
  DecodeStatus (*decode_command)(std::span<const std::uint8_t> in, CommandData& out) noexcept;
};

extern const LayoutCodec kLayout_1_15;
extern const LayoutCodec kLayout_2_5;
extern const LayoutCodec kLayout_2_7;

// The status of a failed pb_decode, from nanopb's error message: "missing required field" ->
// MissingField, "array overflow" / "string overflow" -> FieldTooLarge, anything else Malformed.
DecodeStatus nanopb_decode_failure(const char* errmsg) noexcept;

}  // namespace fri::detail
