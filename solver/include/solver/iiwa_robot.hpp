// The KUKA iiwa 14 as a RobotModel, backed by the generated iiwa14::dynamics code (frame 'contact').
// This header does not include the generated header, so solver users do not pay for it.
#pragma once

#include <array>

#include "solver/robot_model.hpp"

namespace solver {

// The process-wide, stateless iiwa14 model.
const RobotModel& iiwa14_robot() noexcept;

// Limits from the URDF (the generated constants), in the joint order A1..A7.
using Iiwa14Limits = JointLimits;
const JointLimits& iiwa14_limits() noexcept;

// The state-limit box of the reference problems: lower = (q_lower, -v_max), upper = (q_upper, v_max).
void iiwa14_state_limits(VectorX& lower, VectorX& upper) noexcept;

}  // namespace solver
