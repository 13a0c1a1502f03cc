// Task configuration files (YAML, robot/tasks/*.yaml), the controller's part: the control period,
// the task (task/task_reader.hpp), the OCP weights, the MPC and baseline controllers' settings and the
// command guard. The simulated robot's sections (sim, push) belong to the programs that simulate
// (apps/shell/program_task.hpp); this reader leaves them to them.
//
// Loading is strict (task/config_reader.hpp): every required key must be present with the right
// type, every number finite and in range, unknown keys are errors (a typo must not silently keep a
// default), and both targets must be inside the arm's workspace (above the base plane and within 95 %
// of the reach from the shoulder, measured on the generated model). A bad file throws ConfigError
// whose message names the file and the key ("robot/tasks/x.yaml: key 'ocp.horizon': must be an
// integer in [1, 128], got -3"). Not for the real-time path: call it before the loop.
#pragma once

#include <memory>
#include <robots/registry.hpp>
#include <safety/command_guard.hpp>
#include <string>
#include <task/config_reader.hpp>
#include <task/task.hpp>
#include <vector>

#include "control/controller.hpp"
#include "control/mpc.hpp"
#include "control/tsid.hpp"

namespace control {

namespace generic {

// The task of an N-joint robot (the program's robot has dof N).
template <int N>
struct TaskConfig {
  std::string source;              // file name (for messages)
  const robots::Robot* robot = nullptr;  // the robot it was read for (its `robot` key; robots/registry.hpp)
  double duration_s = 10.0;        // default run length
  double control_period_s = 1e-3;  // the one control period: MPC tick, guard, simulated robot step
  JointState<N> initial;           // the arm's start state (also the posture reference q_ref)
  std::shared_ptr<const task::Task> task;  // what the end effector should do (the task section)
  MpcParams<N> mpc;                // OCP, MPC and open-loop PD settings (mode set by the caller)
  TsidParams<N> tsid;              // baseline; q_ref = initial.q
  safety::generic::GuardConfig<N> guard;  // robot_adds_gravity is the transport's, set by the caller
};

// Reads the controller's sections of a document from its top-level section (marks them read; the
// caller calls top.finish() after every other reader). Throws ConfigError.
// The task is for `robot` (the program's, dof N): the file's `robot` key (default iiwa14) must name it and
// its optional `joint_names` list its joints in order, else an error naming the file and the key; the
// initial state, the limits box and the workspace test are the robot's.
template <int N>
TaskConfig<N> read_task_config(task::Section& top, const std::string& source, const robots::Robot& robot);

// The whole document for a program that does not simulate: the controller's sections, the
// simulator's sections (sim, push) accepted unread, nothing else. Throws ConfigError.
template <int N>
TaskConfig<N> read_controller_sections(const task::ConfigDocument& doc, const robots::Robot& robot);
template <int N>
TaskConfig<N> parse_task_config(const std::string& yaml_text, const std::string& source,
                                const std::vector<std::string>& overrides, const robots::Robot& robot);
template <int N>
TaskConfig<N> load_task_config(const std::string& path, const std::vector<std::string>& overrides,
                               const robots::Robot& robot);

// Sets the control period everywhere it is used (--rate); false if it exceeds ocp.node_dt.
template <int N>
bool set_control_period(TaskConfig<N>& task, double period_s) noexcept;

}  // namespace generic

// The 7-joint names (the robot defaults to the iiwa 14).
using TaskConfig = generic::TaskConfig<7>;
using generic::set_control_period;
inline TaskConfig read_task_config(task::Section& top, const std::string& source,
                                   const robots::Robot& robot = robots::iiwa14()) {
  return generic::read_task_config<7>(top, source, robot);
}
inline TaskConfig read_controller_sections(const task::ConfigDocument& doc, const robots::Robot& robot = robots::iiwa14()) {
  return generic::read_controller_sections<7>(doc, robot);
}
inline TaskConfig parse_task_config(const std::string& yaml_text, const std::string& source,
                                    const std::vector<std::string>& overrides = {},
                                    const robots::Robot& robot = robots::iiwa14()) {
  return generic::parse_task_config<7>(yaml_text, source, overrides, robot);
}
inline TaskConfig load_task_config(const std::string& path, const std::vector<std::string>& overrides = {},
                                   const robots::Robot& robot = robots::iiwa14()) {
  return generic::load_task_config<7>(path, overrides, robot);
}

// The workspace test of the task's targets (exposed for tests): empty if reachable, else why not.
std::string target_reachability(const Eigen::Vector3d& p, const robots::Robot& robot = robots::iiwa14());

}  // namespace control
