#include "task/arrivals.hpp"

namespace task {

namespace {
constexpr long kMaxCount = 100'000'000;  // a task whose checkpoints do not advance
}  // namespace

Arrival ArrivalTracker::arrive(double t, const Vector3& ee_position) noexcept {
  const Arrival a{t, next_.label, 1e3 * (ee_position - next_.target).norm()};
  next_ = task_.checkpoint(++index_);
  return a;
}

long ArrivalTracker::count(const Task& task, double duration_s) noexcept {
  long n = 0;
  while (n < kMaxCount && task.checkpoint(n).t <= duration_s) ++n;
  return n;
}

}  // namespace task
