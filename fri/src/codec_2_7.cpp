// The 2.7 layout (fri/proto/fri_2_7.proto): 2.5 plus externalForce (monitorData tag 6), without the
// end-of-message block; the datagram framing (length + CRC-32) is added by codec.cpp.
#include "fri_2_7.pb.h"

#include "codec_layout.hpp"
#include "codec_layout_macros.hpp"

namespace fri::detail {
namespace {

struct Layout_2_7 {
  FRI_LAYOUT_TYPES(fri_2_7)
  static constexpr Version kVersion = Version::V2_7;
  static constexpr bool kCommandedJointPosition = false, kExternalForce = true, kQuaternion = true;
  static constexpr std::size_t kTransformationElements = kQuaternionPoseSize;
};

FRI_LAYOUT_COMMON_ASSERTS(fri_2_7);
static_assert(fri_2_7_MessageMonitorData_externalForce_tag == tag::kMdExternalForce);
static_assert(fri_2_7_QuaternionTransformation_name_tag == tag::kTrName &&
              fri_2_7_QuaternionTransformation_element_tag == tag::kTrElements &&
              fri_2_7_QuaternionTransformation_timestamp_tag == tag::kTrTimestamp);
static_assert(sizeof(fri_2_7_QuaternionTransformation::element) / sizeof(double) == kQuaternionPoseSize &&
              sizeof(fri_2_7_QuaternionTransformation::name) == kMaxNameLength + 1);
static_assert(fri_2_7_MessageMonitorData_measuredCartesianPose_tag == tag::kMdMeasuredCartesianPose &&
              fri_2_7_MessageMonitorData_measuredRedundancyInformation_tag == tag::kMdMeasuredRedundancyInformation &&
              fri_2_7_MessageIpoData_cartesianPose_tag == tag::kIpoCartesianPose &&
              fri_2_7_MessageIpoData_redundancyInformation_tag == tag::kIpoRedundancyInformation &&
              fri_2_7_MessageCommandData_cartesianPose_tag == tag::kCdCartesianPose &&
              fri_2_7_MessageCommandData_redundancyInformation_tag == tag::kCdRedundancyInformation);
static_assert(fri_2_7_RedundancyStrategy_E1 == kRedundancyStrategyE1 && fri_2_7_RedundancyStrategy_NONE == kRedundancyStrategyNone);
static_assert(fri_2_7_ClientCommandMode_JOINT_POSITION == static_cast<int>(ClientCommandMode::JointPosition) &&
              fri_2_7_ClientCommandMode_CARTESIAN_POSE == static_cast<int>(ClientCommandMode::CartesianPose) &&
              _fri_2_7_ClientCommandMode_MAX == max_client_command_mode(Version::V2_7));

}  // namespace

const LayoutCodec kLayout_2_7 = Codec<Layout_2_7>::table();

}  // namespace fri::detail
