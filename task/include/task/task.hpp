// The task: what the end effector should do over time, as the controllers read it. A task is data
// behind this small interface; the MPC turns it into the OCP's end-effector cost terms node by node
// (control/task_costs.hpp), the TSID baseline tracks its current target, and the arrivals metric
// (arrivals.hpp) measures the end effector at its checkpoints. The solver knows no task.
//
//   objective(t, delta)  the end-effector position weight, target and velocity weight of the interval
//                        [t, t + delta] (one OCP node of length delta starting at t);
//   target(t)            the point the end effector heads for at t;
//   checkpoint(i)        the i-th time (i = 0, 1, ...; increasing) the end effector should be at a target;
//   period()             the time after which the task repeats itself (0: it does not).
//
// Implementations are immutable after construction, noexcept and allocation-free in these calls (the
// controllers call them in the real-time loop). pick_place.hpp is the paper's task, reach.hpp a fixed target;
// a new task is a new implementation here and a line in task_reader.cpp's table, nothing in solver/ or
// control/.
#pragma once

#include <Eigen/Core>

namespace task {

using Vector3 = Eigen::Vector3d;

struct EeObjective {
  double position_weight = 0.0;  // weight of |p_ee - target|^2 / 2 over the interval
  Vector3 target = Vector3::Zero();
  double velocity_weight = 0.0;  // weight of |v_ee|^2 / 2 over the interval
};

struct Checkpoint {
  double t = 0.0;
  Vector3 target = Vector3::Zero();
  char label = 'a';  // the target's name in reports
};

class Task {
 public:
  virtual ~Task() = default;
  virtual const char* kind() const noexcept = 0;
  virtual EeObjective objective(double t, double delta) const noexcept = 0;
  virtual Vector3 target(double t) const noexcept = 0;
  virtual Checkpoint checkpoint(long i) const noexcept = 0;
  virtual double period() const noexcept = 0;
};

}  // namespace task
