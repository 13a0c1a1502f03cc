#include "shell/task_options.hpp"

#include <robots/registry.hpp>

namespace shell {

std::vector<std::string> TaskOptions::overrides() const {
  std::vector<std::string> s = sets;
  if (horizon > 0) s.push_back("ocp.horizon=" + std::to_string(horizon));
  if (iterations > 0) s.push_back("mpc.iterations=" + std::to_string(iterations));
  if (iteration_cutoff_us >= 0) s.push_back("mpc.iteration_cutoff_us=" + std::to_string(iteration_cutoff_us));
  if (!disturbance_observer.empty())
    s.push_back(std::string("mpc.disturbance_observer.enabled=") + (disturbance_observer == "on" ? "true" : "false"));
  return s;
}

void add_robot_option(CLI::App& app, TaskOptions& o) { add_robot_option(app, o.robot); }

void add_robot_option(CLI::App& app, std::string& robot) {
  std::vector<std::string> names;
  for (const robots::Robot& r : robots::all()) names.push_back(r.name);
  app.add_option("--robot", robot,
                 "the robot (" + robots::names() +
                     "; robots/registry.hpp); the task file must be for it (its `robot` key; the built-in task is the "
                     "iiwa14's)")
      ->check(CLI::IsMember(names))
      ->capture_default_str();
}

void add_task_options(CLI::App& app, TaskOptions& o, const std::string& cutoff_default) {
  app.add_option("--controller", o.controller, "cl: closed-loop MPC; ol: open-loop MPC (+ joint PD); tsid: task-space inverse dynamics")
      ->check(CLI::IsMember({"cl", "ol", "tsid"}))->capture_default_str();
  app.add_option("--config", o.config, "task YAML (default: the built-in copy of robot/tasks/pick_place.yaml)")
      ->check(CLI::ExistingFile);
  app.add_option("--set", o.sets, "override a config key, e.g. --set ocp.control_weight=1e-4 (repeatable)");
  app.add_option("--horizon", o.horizon, "OCP nodes N (overrides ocp.horizon)")->check(CLI::Range(1, 128));
  app.add_option("--iterations", o.iterations, "max FDDP iterations per tick (overrides mpc.iterations)")
      ->check(CLI::Range(1, 1000));
  app.add_option("--iteration-cutoff-us", o.iteration_cutoff_us,
                 "the tick's compute budget from the measurement on, in us (0 = none; default: " + cutoff_default +
                     "): past it the preparation is cut between nodes and the best available policy is used (budget_cuts)")
      ->check(CLI::Range(0.0, 1e7));
  app.add_option("--disturbance-observer", o.disturbance_observer,
                 "on: offset-free MPC, the joint-torque disturbance estimate subtracted from the command "
                 "(overrides mpc.disturbance_observer.enabled; its gains: --set mpc.disturbance_observer.KEY=VALUE)")
      ->check(CLI::IsMember({"on", "off"}));
}

}  // namespace shell
