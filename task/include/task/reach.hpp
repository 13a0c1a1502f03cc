// Reach and hold: the end effector goes to one target and stays there. Over any interval [t, t + delta]
// the position weight is the constant weight integrated over it, weight * delta (as the pick-and-place
// task integrates its own), the velocity weight epsilon times that. The arrivals metric measures the end
// effector every checkpoint_period s (the first checkpoint after checkpoint_period).
#pragma once

#include "task/task.hpp"

namespace task {

struct ReachParams {
  Vector3 target = Vector3::Zero();
  double weight = 1000.0;           // position weight per s
  double epsilon = 0.02;            // velocity weight / position weight
  double checkpoint_period = 1.0;   // s
};

// nullptr when valid, else the offending field.
const char* validate(const ReachParams& p) noexcept;

class ReachTask final : public Task {
 public:
  // Throws std::invalid_argument naming the field of invalid parameters.
  explicit ReachTask(const ReachParams& p);

  const ReachParams& params() const noexcept { return p_; }
  const char* kind() const noexcept override { return "reach"; }
  // One target at all times, no repetition.
  Vector3 target(double) const noexcept override { return p_.target; }
  double period() const noexcept override { return 0.0; }
  EeObjective objective(double t, double delta) const noexcept override;
  Checkpoint checkpoint(long i) const noexcept override;

 private:
  ReachParams p_;
};

}  // namespace task
