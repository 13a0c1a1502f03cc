#include "task/pick_place.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace task {

namespace {
bool finite_positive(double v) { return std::isfinite(v) && v > 0.0; }
bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }
// 'a' for even half cycles, 'b' for odd ones (negative ones too).
char target_name(long h) noexcept { return (h % 2 + 2) % 2 == 0 ? 'a' : 'b'; }
}  // namespace

const char* validate(const PickPlaceParams& p) noexcept {
  if (!p.target_a.allFinite()) return "target_a";
  if (!p.target_b.allFinite()) return "target_b";
  if (!finite_positive(p.cycle_period)) return "cycle_period";
  if (!finite_positive(p.alpha)) return "alpha";
  if (!std::isfinite(p.beta)) return "beta";
  if (!finite_nonneg(p.epsilon)) return "epsilon";
  if (!finite_nonneg(p.weight_scale)) return "weight_scale";
  return nullptr;
}

PickPlaceTask::PickPlaceTask(const PickPlaceParams& p) : p_(p) {
  if (const char* bad = validate(p)) throw std::invalid_argument(std::string("pick-and-place parameter '") + bad + "' is invalid");
}

long PickPlaceTask::half_cycle(double t) const noexcept {
  return static_cast<long>(std::floor(t / (0.5 * p_.cycle_period)));
}

const Vector3& PickPlaceTask::half_cycle_target(long h) const noexcept {
  return target_name(h) == 'a' ? p_.target_a : p_.target_b;
}

Checkpoint PickPlaceTask::checkpoint(long i) const noexcept {
  return {static_cast<double>(i + 1) * (0.5 * p_.cycle_period), half_cycle_target(i), target_name(i)};
}

EeObjective PickPlaceTask::objective(double t, double delta) const noexcept {
  const double half = 0.5 * p_.cycle_period;
  double w[2] = {0.0, 0.0};  // a, b
  double t1 = t;
  const double t_end = t + delta;
  for (int guard = 0; t1 < t_end && guard < 64; ++guard) {
    const double h = std::floor(t1 / half);
    const double t_half_end = (h + 1.0) * half;
    const double t2 = std::min(t_end, t_half_end);
    const double s1 = t1 - h * half;
    const double s2 = t2 - h * half;
    const int which = target_name(static_cast<long>(h)) == 'a' ? 0 : 1;
    w[which] += (std::exp(p_.alpha * (s2 - p_.beta)) - std::exp(p_.alpha * (s1 - p_.beta))) / p_.alpha;
    t1 = t2;
  }
  EeObjective out;
  const double total = w[0] + w[1];
  out.position_weight = p_.weight_scale * total;
  out.target = total > 0.0 ? Vector3((w[0] * p_.target_a + w[1] * p_.target_b) / total) : p_.target_a;
  out.velocity_weight = p_.epsilon * out.position_weight;
  return out;
}

}  // namespace task
