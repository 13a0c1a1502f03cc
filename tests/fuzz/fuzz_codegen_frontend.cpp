// The generator's front end (codegen/: robot.yaml and URDF -> KinematicTree): any input is a tree or
// a codegen::Error naming the element; nothing else escapes. The input is split at the first line
// "---8<---": the robot.yaml text before it, the URDF after it (without a separator: the URDF with a
// fixed, valid robot.yaml).
#include <string>

#include "error.hpp"
#include "fuzz_target.hpp"
#include "kinematic_tree.hpp"
#include "robot_config.hpp"

namespace {
const char* kDefaultConfig = "name: fuzzbot\nurdf: fuzz.urdf\nee_frame: tool\narmature: 0.1\n";
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  const std::string sep = "---8<---\n";
  const auto at = input.find(sep);
  const std::string config = at == std::string::npos ? kDefaultConfig : input.substr(0, at);
  const std::string urdf = at == std::string::npos ? input : input.substr(at + sep.size());
  try {
    const codegen::RobotConfig c = codegen::parse_config(config, "fuzz/robot.yaml");
    const codegen::KinematicTree t = codegen::build_tree_from_xml(urdf, "fuzz.urdf", c);
    FUZZ_CHECK(!t.bodies.empty());
    FUZZ_CHECK(t.ee_frame >= 0 && t.ee_frame < static_cast<int>(t.frames.size()));
    for (std::size_t i = 0; i < t.bodies.size(); ++i) FUZZ_CHECK(t.bodies[i].parent < static_cast<int>(i));
  } catch (const codegen::Error&) {
    // the expected rejection
  }
  return 0;
}
