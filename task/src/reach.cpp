#include "task/reach.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace task {

const char* validate(const ReachParams& p) noexcept {
  if (!p.target.allFinite()) return "target";
  if (!std::isfinite(p.weight) || p.weight < 0.0) return "weight";
  if (!std::isfinite(p.epsilon) || p.epsilon < 0.0) return "epsilon";
  if (!std::isfinite(p.checkpoint_period) || p.checkpoint_period <= 0.0) return "checkpoint_period";
  return nullptr;
}

ReachTask::ReachTask(const ReachParams& p) : p_(p) {
  if (const char* bad = validate(p)) throw std::invalid_argument(std::string("reach parameter '") + bad + "' is invalid");
}

EeObjective ReachTask::objective(double, double delta) const noexcept {
  const double w = p_.weight * delta;
  return {w, p_.target, p_.epsilon * w};
}

Checkpoint ReachTask::checkpoint(long i) const noexcept {
  return {static_cast<double>(i + 1) * p_.checkpoint_period, p_.target, 'a'};
}

}  // namespace task
