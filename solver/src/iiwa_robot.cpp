// The iiwa 14 as a RobotModel: the generated adapter (solver/generated_robot.hpp) on iiwa14::dynamics
// (frame 'contact', armature in M).
#include "solver/iiwa_robot.hpp"

#include <iiwa14/dynamics.hpp>

#include "solver/generated_robot.hpp"

namespace solver {

namespace {

static_assert(has_solver_size<iiwa14::Model>, "the generated iiwa14 has an unexpected size");

using Iiwa14Robot = GeneratedRobot<iiwa14::Model>;

const Iiwa14Robot kRobot;
const Iiwa14Limits kLimits = generated_limits<iiwa14::Model>();

}  // namespace

const RobotModel& iiwa14_robot() noexcept { return kRobot; }
const Iiwa14Limits& iiwa14_limits() noexcept { return kLimits; }

void iiwa14_state_limits(VectorX& lower, VectorX& upper) noexcept { kLimits.state_box(lower, upper); }

}  // namespace solver
