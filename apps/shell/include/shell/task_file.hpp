// The task file a program runs (robot/tasks/*.yaml): the file given with --config, or the built-in copy
// of robot/tasks/pick_place.yaml (embedded at build time: a program must run on a machine without this
// source tree), with the command line's --set overrides. The controller's sections are
// control::read_controller_sections(doc); a program that simulates reads the simulator's sections too
// (program_task.hpp).
#pragma once

#include <control/task_config.hpp>
#include <optional>
#include <string>
#include <task/config_reader.hpp>
#include <vector>

namespace shell {

// Throws task::ConfigError naming the file and the key.
task::ConfigDocument load_task_document(const std::string& path, const std::vector<std::string>& overrides);

// For a program's start-up: the document and its controller's sections for `robot` (the task must be
// for it, dof N), the control period set to period_s (its --rate). Prints "<program>: <message>" and
// returns false on error.
namespace generic {
template <int N>
bool load_controller_task(const std::string& path, const std::vector<std::string>& overrides, double period_s,
                          const char* program, std::optional<task::ConfigDocument>& doc,
                          control::generic::TaskConfig<N>& out, const robots::Robot& robot);
}  // namespace generic
// The 7-joint one (the robot defaults to the iiwa 14).
inline bool load_controller_task(const std::string& path, const std::vector<std::string>& overrides, double period_s,
                                 const char* program, std::optional<task::ConfigDocument>& doc, control::TaskConfig& out,
                                 const robots::Robot& robot = robots::iiwa14()) {
  return generic::load_controller_task<7>(path, overrides, period_s, program, doc, out, robot);
}

// The built-in task's text.
const char* default_task_text() noexcept;

}  // namespace shell
