#include "task_metrics/arrivals.hpp"

namespace task_metrics {

bool ArrivalTracker::update(double t, const iiwa_solver::VectorQ& q, Arrival& out) noexcept {
  if (t + 0.5 * dt_ < static_cast<double>(next_) * half_) return false;
  iiwa_solver::Vector3 p;
  robot_.ee_position(q, p);
  const long h = next_ - 1;  // the half cycle that ends now
  out = {t, iiwa_solver::half_cycle_target_name(h), 1e3 * (p - iiwa_solver::half_cycle_target(task_, h)).norm()};
  ++next_;
  return true;
}

}  // namespace task_metrics
