// The task configuration of a real-time program: the file given with --config, or the copy of
// robot/tasks/pick_place.yaml built into the binary, with the --set overrides. A bad file or override
// prints "<program>: <message naming the key>" to stderr and returns false (the caller exits 2).
#pragma once

#include <control/task_config.hpp>
#include <iostream>
#include <string>
#include <vector>

#include "default_task.hpp"

namespace app {

inline bool load_task(const std::string& path, const std::vector<std::string>& sets, const char* program,
                      control::TaskConfig& out) {
  try {
    out = path.empty() ? control::parse_task_config(iiwa_mpc::kDefaultTask, "built-in pick_place.yaml", sets)
                       : control::load_task_config(path, sets);
    return true;
  } catch (const std::exception& e) {
    std::cerr << program << ": " << e.what() << "\n";
    return false;
  }
}

}  // namespace app
