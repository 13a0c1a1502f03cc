// The 1.15 layout (fri/proto/fri_1_15.proto): commandedJointPosition (monitorData tag 3), 3x4
// matrix transformations, client command modes 0..3, bare datagrams.
#include "fri_1_15.pb.h"

#include <iterator>

#include "codec_layout.hpp"
#include "codec_layout_macros.hpp"

namespace fri::detail {
namespace {

struct Layout_1_15 {
  FRI_LAYOUT_TRAITS(fri_1_15, Version::V1_15)
};

constexpr WirePair kWire[] = {
    FRI_WIRE_COMMON(fri_1_15, Version::V1_15),
    FRI_WIRE_END_OF_MESSAGE(fri_1_15),
    {fri_1_15_MessageMonitorData_commandedJointPosition_tag, tag::kMdCommandedJointPosition},
    {fri_1_15_Transformation_name_tag, tag::kTrName},
    {fri_1_15_Transformation_matrix_tag, tag::kTrElements},
    {fri_1_15_Transformation_timestamp_tag, tag::kTrTimestamp},
    {sizeof(fri_1_15_Transformation::matrix) / sizeof(double), kTransformationMatrixSize},
    {sizeof(fri_1_15_Transformation::name), kMaxNameLength + 1},
    {fri_1_15_ClientCommandMode_POSITION, static_cast<int>(ClientCommandMode::JointPosition)},
};
static_assert(first_disagreement(kWire) == std::size(kWire), "fri/protocol.hpp disagrees with fri_1_15.proto");

}  // namespace

const LayoutCodec kLayout_1_15 = Codec<Layout_1_15>::table();

}  // namespace fri::detail
