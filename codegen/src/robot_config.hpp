// Robot parameters a URDF cannot carry (robot/<name>/robot.yaml).
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace codegen {

struct RobotConfig {
  std::string path;               // the config file itself
  std::string name;               // C++ namespace of the generated code
  std::string urdf;               // absolute or relative to the config file's folder
  std::string ee_frame;           // end-effector frame: a URDF link name
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};
  std::vector<double> armature;   // one value, or one per moving joint
};

// Reads and validates the YAML file. Throws codegen::Error naming the key.
RobotConfig load_config(const std::string& path);
// The same from the YAML text; `path` names it in messages and anchors a relative urdf.
RobotConfig parse_config(const std::string& text, const std::string& path);

// The URDF path resolved against the config file's folder.
std::string resolved_urdf_path(const RobotConfig& config);

}  // namespace codegen
