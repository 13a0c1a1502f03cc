// The task's tracking metric, for every program that runs a task (the real-time controller's report,
// the simulated closed loop's score): at each checkpoint of the task (task.hpp) the end effector should
// be at the checkpoint's target; ArrivalTracker measures how far it is. Per measured configuration at
// time t: due(t) says whether t reached the next checkpoint (within half a control period); then
// arrive(t, p_ee) records the arrival from the end effector's position and moves to the next one.
// noexcept, no allocation (real-time loops).
#pragma once

#include "task/task.hpp"

namespace task {

struct Arrival {
  double t;
  char target;  // the checkpoint's label
  double ee_error_mm;
};

class ArrivalTracker {
 public:
  // `task` must outlive the tracker.
  ArrivalTracker(const Task& task, double control_dt) noexcept : task_(task), dt_(control_dt), next_(task.checkpoint(0)) {}

  bool due(double t) const noexcept { return t + 0.5 * dt_ >= next_.t; }
  Arrival arrive(double t, const Vector3& ee_position) noexcept;

  // How many checkpoints fall in [0, duration_s] (to size a buffer of arrivals before a run).
  static long count(const Task& task, double duration_s) noexcept;

 private:
  const Task& task_;
  double dt_;
  long index_ = 0;
  Checkpoint next_;
};

}  // namespace task
