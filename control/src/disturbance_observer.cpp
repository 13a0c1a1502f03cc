#include "control/disturbance_observer.hpp"

#include <cmath>
#include <iterator>
#include <stdexcept>
#include <string>

namespace control {

namespace generic {

template <int N>
const char* validate(const DisturbanceObserverParams<N>& p) noexcept {
  if (!std::isfinite(p.bandwidth) || p.bandwidth <= 0.0) return "bandwidth";
  if (p.delay_ticks < 0 || p.delay_ticks > kObserverMaxDelayTicks) return "delay_ticks";
  if (!p.max_torque.allFinite() || (p.max_torque.array() <= 0.0).any()) return "max_torque";
  if (!std::isfinite(p.control_dt) || p.control_dt <= 0.0) return "control_dt";
  return nullptr;
}

}  // namespace generic

const char* to_string(ObserverStatus s) noexcept {
  static constexpr const char* kNames[] = {"ok", "waiting", "saturated", "non_finite"};  // enumerator order
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

namespace generic {

template <int N>
DisturbanceObserver<N>::DisturbanceObserver(const DisturbanceObserverParams& p, const solver::generic::RobotModel<N>& robot)
    : p_(p), robot_(robot) {
  if (const char* bad = validate(p))
    throw std::invalid_argument(std::string("disturbance observer parameter '") + bad + "' is invalid");
  gamma_ = 1.0 - std::exp(-p.bandwidth * p.control_dt);
  reset();
}

template <int N>
void DisturbanceObserver<N>::reset() noexcept {
  d_.setZero();
  for (VectorQ& c : commands_) c.setZero();
  head_ = 0;
  stats_ = ObserverStats{};
  have_prev_ = false;
  known_ = 0;
}

template <int N>
void DisturbanceObserver<N>::interrupt() noexcept {
  have_prev_ = false;
  known_ = 0;
  ++stats_.restarts;
}

template <int N>
void DisturbanceObserver<N>::record_command(const VectorQ& tau) noexcept {
  commands_[static_cast<std::size_t>(head_)] = tau;
  head_ = (head_ + 1) % kRing;
  if (known_ < kRing) ++known_;
}

template <int N>
ObserverStatus DisturbanceObserver<N>::update(double t, const VectorQ& q, const VectorQ& v) noexcept {
  const double dt = t - t_prev_;
  // The interval [t_prev, t] was under the command delay_ticks + 1 ticks old, if it is still known.
  const bool usable = have_prev_ && dt > 0.5 * p_.control_dt && dt < 1.5 * p_.control_dt &&
                      known_ >= p_.delay_ticks + 1;
  ObserverStatus status = ObserverStatus::Waiting;
  if (usable) {
    const int slot = ((head_ - 1 - p_.delay_ticks) % kRing + kRing) % kRing;
    const VectorQ q_mid = 0.5 * (q + q_prev_);
    const VectorQ v_mid = 0.5 * (v + v_prev_);
    const VectorQ a = (v - v_prev_) / dt;
    VectorQ residual;
    robot_.inverse_dynamics(q_mid, v_mid, a, residual);
    residual -= commands_[static_cast<std::size_t>(slot)];
    status = filter(residual);
  } else {
    ++stats_.waiting;
  }
  have_prev_ = q.allFinite() && v.allFinite() && std::isfinite(t);
  t_prev_ = t;
  q_prev_ = q;
  v_prev_ = v;
  return status;
}

// d <- d + gamma (r - d), clamped to the bounds; a non-finite residual resets d to zero.
template <int N>
ObserverStatus DisturbanceObserver<N>::filter(const VectorQ& residual) noexcept {
  if (!residual.allFinite()) {
    d_.setZero();
    ++stats_.non_finite;
    return ObserverStatus::NonFinite;
  }
  d_ += gamma_ * (residual - d_);
  bool clamped = false;
  for (int j = 0; j < d_.size(); ++j) {
    const double lim = p_.max_torque[j];
    if (d_[j] > lim || d_[j] < -lim) {
      d_[j] = std::fmax(-lim, std::fmin(lim, d_[j]));
      clamped = true;
    }
  }
  ++stats_.updates;
  if (!clamped) return ObserverStatus::Ok;
  ++stats_.saturated;
  return ObserverStatus::Saturated;
}

#define CONTROL_OBSERVER(n)                                                   \
  template const char* validate<n>(const DisturbanceObserverParams<n>&) noexcept; \
  template class DisturbanceObserver<n>;
SOLVER_JOINT_COUNTS(CONTROL_OBSERVER)
#undef CONTROL_OBSERVER

}  // namespace generic

}  // namespace control
