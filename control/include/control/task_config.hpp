// Task configuration files (YAML, robot/tasks/*.yaml): the pick-and-place task, the OCP weights, the
// MPC and baseline controllers' settings, the simulated robot and an optional push.
//
// Loading is strict: every required key must be present with the right type, every number finite and
// in range, unknown keys are errors (a typo must not silently keep a default), and both targets must be
// inside the arm's workspace (above the base plane and within 95 % of the reach from the shoulder,
// measured on the generated model). A bad file throws ConfigError whose message names the file and the
// key ("robot/tasks/x.yaml: key 'ocp.horizon': must be an integer in [1, 128], got -3"). Not for the
// real-time path: call it before the loop.
#pragma once

#include <sim/robot_sim.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "control/controller.hpp"
#include "control/mpc.hpp"
#include "control/tsid.hpp"

namespace control {

struct ConfigError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct TaskConfig {
  std::string source;        // file name (for messages)
  double duration_s = 10.0;  // default run length
  JointState initial;        // the arm's start state (also the posture reference q_ref)
  MpcParams mpc;             // OCP, MPC and open-loop PD settings (mode set by the caller)
  TsidParams tsid;           // baseline; q_ref = initial.q
  sim::SimConfig sim;
  bool has_push = false;
  sim::Push push;
};

// Parses YAML text; `source` names it in messages. `overrides` are "dotted.key=value" assignments
// applied to the document first (value in YAML syntax: 1e-4, [0.5, 0.1, 0.9], rk4); an override of a
// key that does not exist in the document is an error too (ConfigError).
TaskConfig parse_task_config(const std::string& yaml_text, const std::string& source,
                             const std::vector<std::string>& overrides = {});
// Reads and parses a file (ConfigError if it cannot be read).
TaskConfig load_task_config(const std::string& path, const std::vector<std::string>& overrides = {});

// The workspace test used for the targets (exposed for tests): empty if reachable, else why not.
std::string target_reachability(const Eigen::Vector3d& p);

}  // namespace control
