// The 2.5 layout (fri/proto/fri_2_5.proto): quaternion transformations, Cartesian poses and
// redundancy information, client command modes 0..4, bare datagrams.
#include "fri_2_5.pb.h"

#include <iterator>

#include "codec_layout.hpp"
#include "codec_layout_macros.hpp"

namespace fri::detail {
namespace {

struct Layout_2_5 {
  FRI_LAYOUT_TRAITS(fri_2_5, Version::V2_5)
};

constexpr WirePair kWire[] = {FRI_WIRE_COMMON(fri_2_5, Version::V2_5), FRI_WIRE_END_OF_MESSAGE(fri_2_5),
                              FRI_WIRE_QUATERNION(fri_2_5)};
static_assert(first_disagreement(kWire) == std::size(kWire), "fri/protocol.hpp disagrees with fri_2_5.proto");

}  // namespace

const LayoutCodec kLayout_2_5 = Codec<Layout_2_5>::table();

}  // namespace fri::detail
