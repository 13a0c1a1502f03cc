// FRI codec front end: picks the layout of the version, adds / checks the 2.7 frame, names the
// statuses. The rules are in fri/codec.hpp; the layouts in codec_<version>.cpp.
#include "fri/codec.hpp"

#include <cstring>
#include <iterator>

#include "codec_detail.hpp"
#include "enum_names.hpp"
#include "fri/framing.hpp"

namespace fri {

namespace detail {
DecodeStatus nanopb_decode_failure(const char* errmsg) noexcept {
  if (errmsg == nullptr) return DecodeStatus::Malformed;
  if (std::strcmp(errmsg, "missing required field") == 0) return DecodeStatus::MissingField;
  if (std::strcmp(errmsg, "array overflow") == 0 || std::strcmp(errmsg, "string overflow") == 0)
    return DecodeStatus::FieldTooLarge;
  return DecodeStatus::Malformed;
}
}  // namespace detail

namespace {

const detail::LayoutCodec& layout(Version v) noexcept {
  switch (v) {
    case Version::V2_5: return detail::kLayout_2_5;
    case Version::V2_7: return detail::kLayout_2_7;
    case Version::V1_15: break;
  }
  return detail::kLayout_1_15;
}

// The protobuf message inside a datagram of version v, or why there is none (rules: codec.hpp).
DecodeStatus message_of(Version v, std::span<const std::uint8_t> in, std::span<const std::uint8_t>& msg) noexcept {
  if (in.empty()) return DecodeStatus::Empty;
  if (in.size() > kMaxDatagramSize) return DecodeStatus::Oversized;
  if (!is_framed(v)) {
    if (detect_framing(in) == Framing::LengthCrc) return DecodeStatus::WrongFraming;
    msg = in;
    return DecodeStatus::Ok;
  }
  switch (unframe(in, msg)) {
    case FrameStatus::Ok: return DecodeStatus::Ok;
    case FrameStatus::TooShort: return DecodeStatus::WrongFraming;
    case FrameStatus::LengthMismatch:
      return detect_framing(in) == Framing::Bare ? DecodeStatus::WrongFraming : DecodeStatus::LengthMismatch;
    case FrameStatus::BadCrc: return DecodeStatus::BadCrc;
  }
  return DecodeStatus::WrongFraming;
}

template <class Data, class Encode>
EncodeStatus encode_framed(Version v, const Data& in, std::span<std::uint8_t> out, std::size_t& len,
                           Encode encode) noexcept {
  len = 0;
  if (!is_framed(v)) return encode(in, out, kMaxDatagramSize, len);
  if (out.size() < kFrameOverhead) return EncodeStatus::BufferTooSmall;
  std::size_t n = 0;
  const EncodeStatus s = encode(in, out.subspan(4, out.size() - kFrameOverhead), kMaxDatagramSize - kFrameOverhead, n);
  if (s != EncodeStatus::Ok) return s;
  if (!frame_in_place(out, n)) return EncodeStatus::BufferTooSmall;
  len = n + kFrameOverhead;
  return EncodeStatus::Ok;
}

}  // namespace

EncodeStatus encode_monitoring(Version v, const MonitoringData& in, std::span<std::uint8_t> out,
                               std::size_t& len) noexcept {
  return encode_framed(v, in, out, len, layout(v).encode_monitoring);
}

DecodeStatus decode_monitoring(Version v, std::span<const std::uint8_t> in, MonitoringData& out) noexcept {
  std::span<const std::uint8_t> msg;
  if (const DecodeStatus s = message_of(v, in, msg); s != DecodeStatus::Ok) return s;
  return layout(v).decode_monitoring(msg, out);
}

EncodeStatus encode_command(Version v, const CommandData& in, std::span<std::uint8_t> out, std::size_t& len) noexcept {
  return encode_framed(v, in, out, len, layout(v).encode_command);
}

DecodeStatus decode_command(Version v, std::span<const std::uint8_t> in, CommandData& out) noexcept {
  std::span<const std::uint8_t> msg;
  if (const DecodeStatus s = message_of(v, in, msg); s != DecodeStatus::Ok) return s;
  return layout(v).decode_command(msg, out);
}

// ---- names ----------------------------------------------------------------------------------
namespace {
// In enumerator order.
constexpr const char* kDecodeStatusNames[] = {"Ok", "Empty", "Oversized", "Malformed", "WrongIdentifier",
                                              "MissingField", "WrongJointCount", "NonFinite", "BadEnum",
                                              "FieldTooLarge", "WrongElementCount", "BadIoValue", "WrongFraming",
                                              "LengthMismatch", "BadCrc"};
static_assert(std::size(kDecodeStatusNames) == kNumDecodeStatus);
constexpr const char* kEncodeStatusNames[] = {"Ok", "BufferTooSmall", "NonFinite", "Failed", "TooLarge", "InvalidField"};
}  // namespace

const char* to_string(DecodeStatus s) noexcept { return detail::enum_name(s, kDecodeStatusNames); }

const char* to_string(EncodeStatus s) noexcept { return detail::enum_name(s, kEncodeStatusNames); }

}  // namespace fri
