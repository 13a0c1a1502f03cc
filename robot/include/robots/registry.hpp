// The robots the programs run: one place that maps a robot's name to its RobotModel (the generated
// adapter, solver/generated_robot.hpp), its joint names, limits and armature (the generated constants,
// from its URDF and robot.yaml) and the simulated arm's settings that depend on the robot. Every robot
// generated in robot/CMakeLists.txt is listed; one whose joint count is not the controllers' (solver::kNq,
// 7: control/ and sim/ use the 7-joint solver) is listed without a model, and asking for it is an error
// naming it and why.
// Start-up only (lookups by name, strings); the entries are constant and live for the whole program.
#pragma once

#include <Eigen/Core>
#include <array>
#include <solver/robot_model.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace robots {

// The simulated arm's settings that depend on the robot (sim/; the reasons for each value are beside it
// in registry.cpp).
struct SimSettings {
  double braking_damping = 0.0;  // N m s/rad: the safety stop's braking torque -D v (sim/safety_monitor.hpp)
  double brake_stiffness = 0.0;  // N m/rad at a 1 ms step: a closed holding brake (sim/drive_plant.hpp)
  double brake_damping = 0.0;    // N m s/rad, the same
  std::vector<std::string> plant_presets;  // the plant presets (sim/plant.hpp) that describe this arm
};

struct Robot {
  std::string name;                        // the generated namespace: iiwa14, panda, ur5
  int dof = 0;                             // the generated model's joint count
  const solver::RobotModel* model = nullptr;  // nullptr: no adapter (dof is not the solver's kNq)
  solver::JointLimits limits{};            // from the URDF (valid with a model)
  std::array<double, solver::kNq> armature{};  // kg m^2 per joint, on diag(M) (valid with a model)
  std::vector<std::string> joint_names;    // in joint order (dof of them)
  std::string ee_frame;                    // the end-effector frame
  // The workspace test of a task's targets: the shoulder is the origin of the link joint 2 moves (on its
  // axis), the reach the distance from it to the end effector at q = 0.
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();
  double reach = 0.0;
  SimSettings sim;

  bool has_model() const noexcept { return model != nullptr; }
  bool has_plant_preset(const std::string& preset) const;
};

// Every generated robot, iiwa14 first.
const std::vector<Robot>& all();
// "iiwa14, panda, ur5".
std::string names();
// The robot of that name, or nullptr.
const Robot* find(std::string_view name);
// The robot of that name with a model; throws std::invalid_argument naming it and why otherwise (unknown:
// the known names; another size: its joint count and the solver's).
const Robot& get(std::string_view name);
// The default robot, the KUKA LBR iiwa 14.
const Robot& iiwa14();

}  // namespace robots
