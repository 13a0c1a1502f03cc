// The 2.7 layout (fri/proto/fri_2_7.proto): 2.5 plus externalForce (monitorData tag 6), without the
// end-of-message block; the datagram framing (length + CRC-32) is added by codec.cpp.
#include "fri_2_7.pb.h"

#include <iterator>

#include "codec_layout.hpp"
#include "codec_layout_macros.hpp"

namespace fri::detail {
namespace {

struct Layout_2_7 {
  FRI_LAYOUT_TRAITS(fri_2_7, Version::V2_7)
};

constexpr WirePair kWire[] = {FRI_WIRE_COMMON(fri_2_7, Version::V2_7), FRI_WIRE_QUATERNION(fri_2_7),
                              {fri_2_7_MessageMonitorData_externalForce_tag, tag::kMdExternalForce}};
static_assert(first_disagreement(kWire) == std::size(kWire), "fri/protocol.hpp disagrees with fri_2_7.proto");

}  // namespace

const LayoutCodec kLayout_2_7 = Codec<Layout_2_7>::table();

}  // namespace fri::detail
