// The task a program runs, on its command line, defined once for every program that runs a controller
// on a task (iiwa-mpc, iiwa-mpc-bringup, iiwa-sim): --controller, --config, --set KEY=VALUE and the
// shortcuts --horizon, --iterations, --iteration-cutoff-us, --disturbance-observer (each an override of the
// task file's key).
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace shell {

struct TaskOptions {
  std::string controller = "cl";  // cl | ol | tsid
  std::string config;              // empty: the built-in task
  std::vector<std::string> sets;
  int horizon = -1, iterations = -1;
  double iteration_cutoff_us = -1;  // < 0: the task file's
  std::string disturbance_observer;  // on | off; empty: the task file's
  std::string robot = "iiwa14";      // --robot (add_robot_option): the robot the program runs
  // The --set overrides followed by those the shortcuts stand for.
  std::vector<std::string> overrides() const;
};

// `cutoff_default` completes the help of --iteration-cutoff-us (what the program uses without it).
void add_task_options(CLI::App& app, TaskOptions& o, const std::string& cutoff_default);
// --robot NAME (robots/registry.hpp), for the programs that run another robot than the iiwa 14.
void add_robot_option(CLI::App& app, TaskOptions& o);
// The same into `robot`, for a program without the task options (iiwa-drive-sim).
void add_robot_option(CLI::App& app, std::string& robot);

}  // namespace shell
