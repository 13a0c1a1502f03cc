#include "shell/task_file.hpp"

#include <iostream>

#include "default_task.hpp"

namespace shell {

task::ConfigDocument load_task_document(const std::string& path, const std::vector<std::string>& overrides) {
  return path.empty() ? task::ConfigDocument(kDefaultTask, "built-in pick_place.yaml", overrides)
                      : task::ConfigDocument::from_file(path, overrides);
}

bool load_controller_task(const std::string& path, const std::vector<std::string>& overrides, double period_s,
                          const char* program, std::optional<task::ConfigDocument>& doc, control::TaskConfig& out,
                          const robots::Robot& robot) {
  try {
    doc = load_task_document(path, overrides);
    out = control::read_controller_sections(*doc, robot);
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return false;
  }
  if (!control::set_control_period(out, period_s)) {
    std::cerr << program << ": a control period of " << period_s << " s does not fit the task (it must not exceed ocp.node_dt = "
              << out.mpc.node_dt << " s)\n";
    return false;
  }
  return true;
}

const char* default_task_text() noexcept { return kDefaultTask; }

}  // namespace shell
