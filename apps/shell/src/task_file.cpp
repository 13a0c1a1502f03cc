#include "shell/task_file.hpp"

#include <iostream>

#include "default_task.hpp"

namespace shell {

task::ConfigDocument load_task_document(const std::string& path, const std::vector<std::string>& overrides) {
  return path.empty() ? task::ConfigDocument(kDefaultTask, "built-in pick_place.yaml", overrides)
                      : task::ConfigDocument::from_file(path, overrides);
}

template <int N>
bool generic::load_controller_task(const std::string& path, const std::vector<std::string>& overrides, double period_s,
                                   const char* program, std::optional<task::ConfigDocument>& doc,
                                   control::generic::TaskConfig<N>& out, const robots::Robot& robot) {
  try {
    doc = load_task_document(path, overrides);
    out = control::generic::read_controller_sections<N>(*doc, robot);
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

#define SHELL_LOAD_CONTROLLER_TASK(N)                                                                             \
  template bool generic::load_controller_task<N>(const std::string&, const std::vector<std::string>&, double, \
                                                 const char*, std::optional<task::ConfigDocument>&,            \
                                                 control::generic::TaskConfig<N>&, const robots::Robot&);
SOLVER_JOINT_COUNTS(SHELL_LOAD_CONTROLLER_TASK)
#undef SHELL_LOAD_CONTROLLER_TASK

const char* default_task_text() noexcept { return kDefaultTask; }

}  // namespace shell
