// The 2.5 layout (fri/proto/fri_2_5.proto): quaternion transformations, Cartesian poses and
// redundancy information, client command modes 0..4, bare datagrams.
#include "fri_2_5.pb.h"

#include "codec_layout.hpp"
#include "codec_layout_macros.hpp"

namespace fri::detail {
namespace {

struct Layout_2_5 {
  FRI_LAYOUT_TYPES(fri_2_5)
  static constexpr Version kVersion = Version::V2_5;
  static constexpr bool kCommandedJointPosition = false, kExternalForce = false, kQuaternion = true;
  static constexpr std::size_t kTransformationElements = kQuaternionPoseSize;
};

FRI_LAYOUT_COMMON_ASSERTS(fri_2_5);
static_assert(fri_2_5_FRIMonitoringMessage_endOfMessageData_tag == tag::kMonEndOfMessageData &&
              fri_2_5_FRICommandMessage_endOfMessageData_tag == tag::kCmdEndOfMessageData);
static_assert(fri_2_5_QuaternionTransformation_name_tag == tag::kTrName &&
              fri_2_5_QuaternionTransformation_element_tag == tag::kTrElements &&
              fri_2_5_QuaternionTransformation_timestamp_tag == tag::kTrTimestamp);
static_assert(sizeof(fri_2_5_QuaternionTransformation::element) / sizeof(double) == kQuaternionPoseSize &&
              sizeof(fri_2_5_QuaternionTransformation::name) == kMaxNameLength + 1);
static_assert(fri_2_5_MessageMonitorData_measuredCartesianPose_tag == tag::kMdMeasuredCartesianPose &&
              fri_2_5_MessageMonitorData_measuredRedundancyInformation_tag == tag::kMdMeasuredRedundancyInformation &&
              fri_2_5_MessageIpoData_cartesianPose_tag == tag::kIpoCartesianPose &&
              fri_2_5_MessageIpoData_redundancyInformation_tag == tag::kIpoRedundancyInformation &&
              fri_2_5_MessageCommandData_cartesianPose_tag == tag::kCdCartesianPose &&
              fri_2_5_MessageCommandData_redundancyInformation_tag == tag::kCdRedundancyInformation);
static_assert(fri_2_5_RedundancyStrategy_E1 == kRedundancyStrategyE1 && fri_2_5_RedundancyStrategy_NONE == kRedundancyStrategyNone);
static_assert(fri_2_5_ClientCommandMode_JOINT_POSITION == static_cast<int>(ClientCommandMode::JointPosition) &&
              fri_2_5_ClientCommandMode_CARTESIAN_POSE == static_cast<int>(ClientCommandMode::CartesianPose) &&
              _fri_2_5_ClientCommandMode_MAX == max_client_command_mode(Version::V2_5));

}  // namespace

const LayoutCodec kLayout_2_5 = Codec<Layout_2_5>::table();

}  // namespace fri::detail
