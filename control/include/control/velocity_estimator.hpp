// Joint velocity from measured positions, as on the real arm (FRI sends positions, not velocities):
// a finite difference over the robot's own time stamps, through a first-order low-pass filter,
//   v_fd = (q_k - q_{k-1}) / (t_k - t_{k-1}),   v_k = v_{k-1} + a (v_fd - v_{k-1}),
//   a = 1 - exp(-2 pi f_c dt)   (a = 1, the raw difference, when f_c = 0).
// A lost message just makes dt longer. A non-positive or implausible dt (>= max_gap_s) or a
// non-finite sample restarts the estimate (v = 0 until two good samples). noexcept, no allocation.
#pragma once

#include <cmath>

#include "control/controller.hpp"

namespace control {

namespace generic {

// Of an N-joint arm.
template <int N>
class VelocityEstimator {
 public:
  using VectorQ = solver::generic::VectorQ<N>;

  explicit VelocityEstimator(double cutoff_hz = 0.0, double max_gap_s = 0.1) noexcept
      : cutoff_hz_(cutoff_hz), max_gap_s_(max_gap_s) {}

  void reset() noexcept {
    have_prev_ = false;
    v_.setZero();
  }

  // Returns the estimate after the sample (q at time t, s).
  const VectorQ& update(double t, const VectorQ& q) noexcept {
    if (!q.allFinite() || !std::isfinite(t)) {
      reset();
      return v_;
    }
    const double dt = t - t_prev_;
    if (have_prev_ && dt > 0.0 && dt < max_gap_s_) {
      const VectorQ v_fd = (q - q_prev_) / dt;
      const double a = cutoff_hz_ > 0.0 ? 1.0 - std::exp(-2.0 * M_PI * cutoff_hz_ * dt) : 1.0;
      v_ += a * (v_fd - v_);
    } else {
      v_.setZero();
    }
    q_prev_ = q;
    t_prev_ = t;
    have_prev_ = true;
    return v_;
  }

  const VectorQ& velocity() const noexcept { return v_; }

 private:
  double cutoff_hz_, max_gap_s_;
  bool have_prev_ = false;
  double t_prev_ = 0.0;
  VectorQ q_prev_ = VectorQ::Zero();
  VectorQ v_ = VectorQ::Zero();
};

}  // namespace generic

using VelocityEstimator = generic::VelocityEstimator<7>;

}  // namespace control
