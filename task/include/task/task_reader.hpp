// The `task` section of a task file (robot/tasks/*.yaml): which task and its data.
//
//   task:
//     kind: pick_place      # optional, default pick_place; one of the kinds of task_reader.cpp's table
//     target_a: [x, y, z]   # ... the kind's own keys: pick_place (pick_place.hpp) target_a, target_b,
//                           # cycle_period, alpha, beta, epsilon, weight_scale; reach (reach.hpp)
//                           # target, weight, epsilon (optional), checkpoint_period (optional)
//
// Every target is checked with the robot's reachability test, which the caller gives (the robot is not
// the task's business): a target it refuses fails naming the key and the reason. Strict like every
// section (config_reader.hpp): a missing or unknown key throws ConfigError naming it. Start-up only.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "task/config_reader.hpp"
#include "task/task.hpp"

namespace task {

// Empty when the robot can reach p, else why not ("out of reach: ...").
using Reachability = std::function<std::string(const Vector3& p)>;

// Reads top's `task` section (marks it read).
std::shared_ptr<const Task> read_task(Section& top, const Reachability& reachable);

}  // namespace task
