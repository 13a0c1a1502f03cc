// The robots the programs run: one place that maps a robot's name to its RobotModel (the generated
// adapter, solver/generated_robot.hpp), its joint names, limits and armature (the generated constants,
// from its URDF and robot.yaml) and the simulated arm's settings that depend on the robot. Every robot
// generated in robot/CMakeLists.txt is listed. The model, limits and armature are per joint count: arm<N>()
// is the robot's for N = dof (control/, sim/ and the closed loop are templates on N, instantiated for
// SOLVER_JOINT_COUNTS), empty for every other N; a program picks N once at start-up from dof. A robot whose
// joint count the solver is not compiled for is listed without a model, and asking for it is an error
// naming it and why.
// Start-up only (lookups by name, strings); the entries are constant and live for the whole program.
#pragma once

#include <Eigen/Core>
#include <array>
#include <solver/robot_model.hpp>
#include <string>
#include <string_view>
#include <tuple>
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

// The robot's model of N joints: its adapter, its URDF limits and armature (kg m^2 per joint, on diag(M)).
template <int N>
struct Arm {
  const solver::generic::RobotModel<N>* model = nullptr;  // nullptr: the robot has not N joints
  solver::generic::JointLimits<N> limits{};
  std::array<double, N> armature{};
};

struct Robot {
  std::string name;                        // the generated namespace: iiwa14, panda, ur5
  int dof = 0;                             // the generated model's joint count
  // Per solver joint count (SOLVER_JOINT_COUNTS): arm<dof>() has the model, the others are empty.
  solver::PerJointCount<Arm> arms;
  std::vector<std::string> joint_names;    // in joint order (dof of them)
  std::string ee_frame;                    // the end-effector frame
  // The workspace test of a task's targets: the shoulder is the origin of the link joint 2 moves (on its
  // axis), the reach the distance from it to the end effector at q = 0.
  Eigen::Vector3d shoulder = Eigen::Vector3d::Zero();
  double reach = 0.0;
  SimSettings sim;

  template <int N>
  const Arm<N>& arm() const noexcept {
    return std::get<Arm<N>>(arms);
  }
  // A model of its own joint count (dof): the solver is compiled for it.
  bool has_model() const noexcept {
    return std::apply([](const auto&... a) { return ((a.model != nullptr) || ...); }, arms);
  }
  bool has_plant_preset(const std::string& preset) const;
};

// Every generated robot, iiwa14 first.
const std::vector<Robot>& all();
// "iiwa14, panda, ur5".
std::string names();
// The robot of that name, or nullptr.
const Robot* find(std::string_view name);
// The robot of that name with a model; throws std::invalid_argument naming it and why otherwise (unknown:
// the known names; no model: its joint count and the solver's).
const Robot& get(std::string_view name);
// The same for a program built for `joints`-joint arms only: a robot of another size is refused naming
// its joint count and the program's.
const Robot& get(std::string_view name, int joints);
// The default robot, the KUKA LBR iiwa 14.
const Robot& iiwa14();

}  // namespace robots
