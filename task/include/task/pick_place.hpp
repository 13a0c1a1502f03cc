// The paper's pick-and-place task (Kleff et al., ICRA 2021, eq. 12-16): the end effector alternates
// between targets p^a and p^b every half cycle Tc/2. Half cycle h covers [h Tc/2, (h + 1) Tc/2); its
// target is p^a for even h, p^b for odd h, and its end is checkpoint h. During its half cycle a target's
// weight grows as e^{alpha (s - beta)}, s = time since the half cycle started; an interval [t, t + delta]
// gets the integral of that weight over it,
//   w^a(t) = int_{[t, t+delta] in a's half cycles} e^{alpha (s(tau) - beta)} dtau   (w^b likewise),
//   w(t) = w^a + w^b,  p(t) = (w^a p^a + w^b p^b) / w(t),  velocity weight = epsilon w(t),
// each scaled by weight_scale.
#pragma once

#include "task/task.hpp"

namespace task {

struct PickPlaceParams {
  Vector3 target_a = Vector3::Zero();
  Vector3 target_b = Vector3::Zero();
  double cycle_period = 2.0;  // Tc (s)
  double alpha = 40.0;
  double beta = 0.85;         // s
  double epsilon = 0.02;
  double weight_scale = 1.0;  // multiplies w(t)
};

// nullptr when valid, else the offending field (e.g. "cycle_period").
const char* validate(const PickPlaceParams& p) noexcept;

class PickPlaceTask final : public Task {
 public:
  // Throws std::invalid_argument naming the field of invalid parameters.
  explicit PickPlaceTask(const PickPlaceParams& p);

  const char* kind() const noexcept override { return "pick_place"; }
  EeObjective objective(double t, double delta) const noexcept override;
  Vector3 target(double t) const noexcept override { return half_cycle_target(half_cycle(t)); }
  Checkpoint checkpoint(long i) const noexcept override;
  double period() const noexcept override { return p_.cycle_period; }

  long half_cycle(double t) const noexcept;
  const Vector3& half_cycle_target(long h) const noexcept;
  const PickPlaceParams& params() const noexcept { return p_; }

 private:
  PickPlaceParams p_;
};

}  // namespace task
