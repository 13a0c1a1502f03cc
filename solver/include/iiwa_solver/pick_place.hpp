// Time-varying weights of the paper's pick-and-place task (Kleff et al., ICRA 2021, eq. 12-16):
// the end effector alternates between targets p^a and p^b every half cycle Tc/2. During its half
// cycle a target's weight grows as e^{alpha (s - beta)}, s = time since the half cycle started; a node
// covering [t, t + delta] gets the integral of that weight over its interval,
//   w^a(t) = int_{[t, t+delta] in a's half cycles} e^{alpha (s(tau) - beta)} dtau   (w^b likewise),
//   w(t) = w^a + w^b,  p(t) = (w^a p^a + w^b p^b) / w(t),  velocity weight = epsilon w(t).
// apply_pick_place() writes them into a solver's nodes between solves (no allocation).
#pragma once

#include "iiwa_solver/fddp.hpp"

namespace iiwa_solver {

struct PickPlaceParams {
  Vector3 target_a = Vector3::Zero();
  Vector3 target_b = Vector3::Zero();
  double cycle_period = 2.0;  // Tc (s)
  double alpha = 40.0;
  double beta = 0.85;         // s
  double epsilon = 0.02;
  double weight_scale = 1.0;  // multiplies w(t)
};

struct PickPlaceWeights {
  double position_weight = 0.0;
  Vector3 target = Vector3::Zero();
  double velocity_weight = 0.0;
};

// Half cycle h covers [h Tc/2, (h + 1) Tc/2); its target is p^a for even h, p^b for odd h (the one
// definition of the task's alternation, used by the weights, the TSID baseline and the arrival check).
long half_cycle(const PickPlaceParams& p, double t) noexcept;
const Vector3& half_cycle_target(const PickPlaceParams& p, long h) noexcept;
inline char half_cycle_target_name(long h) noexcept { return (h % 2 + 2) % 2 == 0 ? 'a' : 'b'; }

PickPlaceWeights pick_place_weights(const PickPlaceParams& p, double t, double delta) noexcept;

// Node k (0..N) gets the weights of [t0 + k dt, t0 + (k+1) dt].
Status apply_pick_place(FddpSolver& solver, const PickPlaceParams& p, double t0) noexcept;

}  // namespace iiwa_solver
