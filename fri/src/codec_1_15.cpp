// The 1.15 layout (fri/proto/fri_1_15.proto): commandedJointPosition (monitorData tag 3), 3x4
// matrix transformations, client command modes 0..3, bare datagrams.
#include "fri_1_15.pb.h"

#include "codec_layout.hpp"
#include "codec_layout_macros.hpp"

namespace fri::detail {
namespace {

struct Layout_1_15 {
  FRI_LAYOUT_TYPES(fri_1_15)
  static constexpr Version kVersion = Version::V1_15;
  static constexpr bool kCommandedJointPosition = true, kExternalForce = false, kQuaternion = false;
  static constexpr std::size_t kTransformationElements = kTransformationMatrixSize;
};

FRI_LAYOUT_COMMON_ASSERTS(fri_1_15);
static_assert(fri_1_15_MessageMonitorData_commandedJointPosition_tag == tag::kMdCommandedJointPosition);
static_assert(fri_1_15_FRIMonitoringMessage_endOfMessageData_tag == tag::kMonEndOfMessageData &&
              fri_1_15_FRICommandMessage_endOfMessageData_tag == tag::kCmdEndOfMessageData);
static_assert(fri_1_15_Transformation_name_tag == tag::kTrName && fri_1_15_Transformation_matrix_tag == tag::kTrElements &&
              fri_1_15_Transformation_timestamp_tag == tag::kTrTimestamp);
static_assert(sizeof(fri_1_15_Transformation::matrix) / sizeof(double) == kTransformationMatrixSize &&
              sizeof(fri_1_15_Transformation::name) == kMaxNameLength + 1);
static_assert(fri_1_15_ClientCommandMode_POSITION == static_cast<int>(ClientCommandMode::JointPosition) &&
              _fri_1_15_ClientCommandMode_MAX == max_client_command_mode(Version::V1_15));

}  // namespace

const LayoutCodec kLayout_1_15 = Codec<Layout_1_15>::table();

}  // namespace fri::detail
