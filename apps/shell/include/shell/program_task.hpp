// The task file as the programs read it: the controller's sections (control/task_config.hpp) plus the
// simulated robot's (sim, push), read here so that control/ never knows the simulator. Strict, like the
// controller's reader: unknown keys anywhere are errors naming the key.
//
//   sim:   substeps, integrator (rk4 | semi_implicit_euler), position_noise, encoder_resolution,
//          velocity_noise, command_delay_ticks, seed  -> sim::SimConfig (control_dt = control_period);
//          velocity_cutoff_hz: > 0 makes the loop estimate the velocity from the measured positions
//          (control::VelocityEstimator, as the FRI client does) instead of reading the simulator's;
//   plant: preset (ideal | iiwa) and the keys of sim/plant.hpp, each a value or `preset`
//          -> SimConfig::plant (+ the preset's encoder, delay and velocity estimation; a delay longer
//          than ocp.node_dt is an error naming plant.delay_ticks);
//   push:  start, duration, force (an end-effector push).
// The document is the task file or the built-in one (task_file.hpp).
#pragma once

#include <CLI/CLI.hpp>
#include <control/task_config.hpp>
#include <nlohmann/json_fwd.hpp>
#include <sim/robot_sim.hpp>
#include <string>
#include <vector>

namespace shell {

namespace generic {

// Of an N-joint robot.
template <int N>
struct SimTask {
  sim::generic::SimConfig<N> config;  // control_dt = the task's control period
  double velocity_cutoff_hz = 0.0;  // 0: the simulator's velocity
  bool has_push = false;
  sim::Push push;
};

template <int N>
struct ProgramTask {
  control::generic::TaskConfig<N> task;
  SimTask<N> sim;
};

// Every section of a document for `robot` (dof N; throws task::ConfigError naming the key): the task must
// be for that robot (control/task_config.hpp), the simulated arm is that robot with its settings
// (robots::SimSettings), and plant.preset must be one of the robot's presets.
template <int N>
ProgramTask<N> read_program_task(const task::ConfigDocument& doc, const robots::Robot& robot);
// The document is `path`, or the built-in pick_place.yaml when path is empty; with the overrides.
template <int N>
ProgramTask<N> load_program_task(const std::string& path, const std::vector<std::string>& overrides,
                                 const robots::Robot& robot);
// The same for a program's start-up, for the robot named `robot` (its --robot): prints
// "<program>: <message>" and returns false on error (an unknown robot, one without a model or of another
// joint count than N too).
template <int N>
bool load_task(const std::string& path, const std::vector<std::string>& overrides, const char* program,
               ProgramTask<N>& out, const std::string& robot = "iiwa14");
// The report's plant section: preset, seed and every effect's value.
template <int N>
nlohmann::json plant_report(const sim::generic::SimConfig<N>& c, double velocity_cutoff_hz);
// Sets the control period of both parts (--rate); false if it exceeds ocp.node_dt.
template <int N>
bool set_control_period(ProgramTask<N>& t, double period_s) noexcept;

}  // namespace generic

// --plant ideal|iiwa (the task file's plant.preset), appended to `sets` as plant.preset=NAME.
void add_plant_option(CLI::App& app, std::vector<std::string>& sets);

// The 7-joint names.
using SimTask = generic::SimTask<7>;
using ProgramTask = generic::ProgramTask<7>;
inline ProgramTask read_program_task(const task::ConfigDocument& doc, const robots::Robot& robot = robots::iiwa14()) {
  return generic::read_program_task<7>(doc, robot);
}
inline ProgramTask load_program_task(const std::string& path, const std::vector<std::string>& overrides,
                                     const robots::Robot& robot = robots::iiwa14()) {
  return generic::load_program_task<7>(path, overrides, robot);
}
using generic::load_task;
using generic::plant_report;
using generic::set_control_period;

}  // namespace shell
