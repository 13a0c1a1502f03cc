// Builds the controller a program asks for from the task: the closed- or open-loop MPC on a given
// robot model, or the TSID baseline (on the generated iiwa14 model: it needs M, nle and the EE
// kinematics directly). Start-up only (allocates, throws ConfigError for an unknown name).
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

// Every controller pursues task.task (shared with the controller).
std::unique_ptr<Controller> make_controller(const TaskConfig& task, ControllerKind kind,
                                            const solver::RobotModel& robot);

}  // namespace control
