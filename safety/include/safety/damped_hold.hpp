// The damped hold: the one defined fallback torque of this project, tau = -D v per joint (a viscous
// brake on every joint; the arm's gravity is compensated by whoever holds it: the KUKA controller on
// FRI, the caller's g(q) on a bus that carries the whole torque). Zero torque for a joint whose
// velocity is not finite (no NaN may reach a motor). Used by the controller's command guard, the
// simulated robot's own safe hold, and the drive firmware's quick stop (one joint: the scalar form).
// Header-only, noexcept, no allocation; depends on nothing but Eigen's fixed-size types.
#pragma once

#include <cmath>

namespace safety {

// One joint: -damping * v, or 0 when v is not finite.
inline double damped_hold(double v, double damping) noexcept {
  return std::isfinite(v) ? -damping * v : 0.0;
}

// Every joint of a fixed-size Eigen vector (or anything with size() and operator[]).
template <class Vec>
void damped_hold(const Vec& v, double damping, Vec& tau) noexcept {
  for (int i = 0; i < static_cast<int>(v.size()); ++i) tau[i] = damped_hold(v[i], damping);
}

}  // namespace safety
