// Builds the controller a program asks for from the task: the closed- or open-loop MPC on a given
// robot model, or the TSID baseline (on the same model: M, nle and the EE kinematics). Generic over
// the robot's joint count N. Start-up only (allocates, throws ConfigError for an unknown name).
#pragma once

#include <solver/robot_model.hpp>
#include <memory>
#include <string>
#include <string_view>

#include "control/controller.hpp"
#include "control/task_config.hpp"

namespace control {

enum class ControllerKind { ClosedLoopMpc, OpenLoopMpc, Tsid };
const char* to_string(ControllerKind k) noexcept;                  // "cl", "ol", "tsid"
bool parse_controller_kind(std::string_view name, ControllerKind& out) noexcept;
ControllerKind controller_kind(const std::string& name);          // throws ConfigError naming it

namespace generic {
// Every controller pursues task.task (shared with the controller).
template <int N>
std::unique_ptr<Controller<N>> make_controller(const TaskConfig<N>& task, ControllerKind kind,
                                               const solver::generic::RobotModel<N>& robot);
}  // namespace generic

using generic::make_controller;

}  // namespace control
