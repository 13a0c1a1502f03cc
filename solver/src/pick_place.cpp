#include "iiwa_solver/pick_place.hpp"

#include <cmath>

namespace iiwa_solver {

long half_cycle(const PickPlaceParams& p, double t) noexcept {
  return static_cast<long>(std::floor(t / (0.5 * p.cycle_period)));
}

const Vector3& half_cycle_target(const PickPlaceParams& p, long h) noexcept {
  return half_cycle_target_name(h) == 'a' ? p.target_a : p.target_b;
}

PickPlaceWeights pick_place_weights(const PickPlaceParams& p, double t, double delta) noexcept {
  const double half = 0.5 * p.cycle_period;
  double w[2] = {0.0, 0.0};  // a, b
  double t1 = t;
  const double t_end = t + delta;
  for (int guard = 0; t1 < t_end && guard < 64; ++guard) {
    const double h = std::floor(t1 / half);
    const double t_half_end = (h + 1.0) * half;
    const double t2 = std::min(t_end, t_half_end);
    const double s1 = t1 - h * half;
    const double s2 = t2 - h * half;
    const int which = half_cycle_target_name(static_cast<long>(h)) == 'a' ? 0 : 1;
    w[which] += (std::exp(p.alpha * (s2 - p.beta)) - std::exp(p.alpha * (s1 - p.beta))) / p.alpha;
    t1 = t2;
  }
  PickPlaceWeights out;
  const double total = w[0] + w[1];
  out.position_weight = p.weight_scale * total;
  out.target = total > 0.0 ? Vector3((w[0] * p.target_a + w[1] * p.target_b) / total) : p.target_a;
  out.velocity_weight = p.epsilon * out.position_weight;
  return out;
}

Status apply_pick_place(FddpSolver& solver, const PickPlaceParams& p, double t0) noexcept {
  const int N = solver.horizon();
  const double dt = solver.problem().dt;
  for (int k = 0; k <= N; ++k) {
    const PickPlaceWeights w = pick_place_weights(p, t0 + k * dt, dt);
    Status s = solver.set_ee_position(k, w.position_weight, w.target);
    if (s != Status::Ok) return s;
    s = solver.set_ee_velocity_weight(k, w.velocity_weight);
    if (s != Status::Ok) return s;
  }
  return Status::Ok;
}

}  // namespace iiwa_solver
