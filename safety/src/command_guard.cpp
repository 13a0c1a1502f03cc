#include "safety/command_guard.hpp"

#include <cmath>
#include <limits>
#include <safety/damped_hold.hpp>
#include <stdexcept>
#include <string>

namespace safety {

namespace {

bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }

template <std::size_t N>
solver::generic::VectorQ<static_cast<int>(N)> to_vector(const std::array<double, N>& a) {
  solver::generic::VectorQ<static_cast<int>(N)> v;
  for (std::size_t i = 0; i < N; ++i) v(static_cast<int>(i)) = a[i];
  return v;
}

}  // namespace

namespace generic {

template <int N>
const char* validate(const GuardConfig<N>& c) noexcept {
  if (c.torque_limit.hasNaN() || (c.torque_limit.array() <= 0.0).any()) return "torque_limit";
  if (!(c.torque_rate_limit > 0.0) || std::isnan(c.torque_rate_limit)) return "torque_rate_limit";
  if (!finite_nonneg(c.position_margin)) return "position_margin";
  if (!(c.velocity_factor >= 1.0) || !std::isfinite(c.velocity_factor)) return "velocity_factor";
  if (!finite_nonneg(c.hold_damping)) return "hold_damping";
  if (c.min_hold_cycles < 1) return "min_hold_cycles";
  if (!(c.period_s > 0.0) || !std::isfinite(c.period_s)) return "period_s";
  return nullptr;
}

}  // namespace generic

const char* to_string(GuardReason r) noexcept {
  static constexpr const char* kNames[] = {"none",          "measurement_non_finite", "position_out_of_range",
                                           "velocity_out_of_range", "controller_fallback",    "command_non_finite"};
  static_assert(std::size(kNames) == kNumGuardReasons);
  const auto i = static_cast<std::size_t>(r);
  return i < std::size(kNames) ? kNames[i] : "unknown";
}

namespace generic {

template <int N>
CommandGuard<N>::CommandGuard(const GuardConfig& c, const solver::generic::JointLimits<N>& limits,
                              const solver::generic::RobotModel<N>& robot)
    : cfg_(c), robot_(robot) {
  if (const char* bad = validate(c)) throw std::invalid_argument(std::string("guard parameter '") + bad + "' is invalid");
  q_lower_ = to_vector(limits.q_lower);
  q_upper_ = to_vector(limits.q_upper);
  v_max_ = to_vector(limits.v_max);
  const VectorQ effort = to_vector(limits.effort);
  if (q_lower_.hasNaN() || q_upper_.hasNaN() || (q_lower_.array() > q_upper_.array()).any())
    throw std::invalid_argument("guard: the robot's position limits are invalid");
  if (!v_max_.allFinite() || (v_max_.array() <= 0.0).any())
    throw std::invalid_argument("guard: the robot's velocity limits must be finite and positive");
  if (!effort.allFinite() || (effort.array() <= 0.0).any())
    throw std::invalid_argument("guard: the robot's effort limits must be finite and positive");
  limit_ = effort.cwiseMin(c.torque_limit);
}

template <int N>
void CommandGuard<N>::reset() noexcept {
  prev_sent_.setZero();
  hold_left_ = 0;
  measurement_failed_ = false;
}

template <int N>
void CommandGuard<N>::trip(GuardReason r, int joint, double value) noexcept {
  GuardEvent e{counters_.cycles, joint, r, value};
  if (counters_.trips == 0) counters_.first_trip = e;
  counters_.last_trip = e;
  ++counters_.trips;
  ++counters_.trips_by_reason[static_cast<std::size_t>(r)];
  hold_left_ = cfg_.min_hold_cycles;
}

template <int N>
bool CommandGuard<N>::check_measurement(const JointState& x) noexcept {
  measurement_failed_ = true;
  for (int i = 0; i < N; ++i) {
    if (!std::isfinite(x.q(i))) return trip(GuardReason::MeasurementNonFinite, i, x.q(i)), false;
    if (!std::isfinite(x.v(i))) return trip(GuardReason::MeasurementNonFinite, i, x.v(i)), false;
  }
  for (int i = 0; i < N; ++i) {
    if (x.q(i) < q_lower_(i) - cfg_.position_margin || x.q(i) > q_upper_(i) + cfg_.position_margin)
      return trip(GuardReason::PositionOutOfRange, i, x.q(i)), false;
    if (std::abs(x.v(i)) > cfg_.velocity_factor * v_max_(i)) return trip(GuardReason::VelocityOutOfRange, i, x.v(i)), false;
  }
  measurement_failed_ = false;
  last_good_q_ = x.q;
  have_good_q_ = true;
  return true;
}

// The damped hold as a whole torque: g(q) - D v, with g at the last usable position (zero gravity
// torque before any, which only matters on a bus that carries the whole torque).
template <int N>
void CommandGuard<N>::hold_torque(const JointState& x, VectorQ& tau, VectorQ& g) noexcept {
  g.setZero();
  if (have_good_q_) robot_.gravity(x.q.allFinite() ? x.q : last_good_q_, g);
  if (!g.allFinite()) g.setZero();
  VectorQ damp;
  safety::damped_hold(x.v, cfg_.hold_damping, damp);
  tau = g + damp;
}

template <int N>
void CommandGuard<N>::apply_limits(const VectorQ& tau_in, const VectorQ& g) noexcept {
  const double step = cfg_.torque_rate_limit * cfg_.period_s;
  VectorQ sent = cfg_.robot_adds_gravity ? VectorQ(tau_in - g) : tau_in;
  bool clamped = false, rated = false;
  for (int i = 0; i < N; ++i) {
    // The box on the whole torque (and, where the robot adds g, on the wire value), as bounds on `sent`.
    double lo = -limit_(i), hi = limit_(i);
    if (cfg_.robot_adds_gravity) {
      lo = std::fmax(lo, -limit_(i) - g(i));
      hi = std::fmin(hi, limit_(i) - g(i));
    }
    double s = sent(i);
    const double r = std::fmin(prev_sent_(i) + step, std::fmax(prev_sent_(i) - step, s));
    if (r != s) {
      rated = true;
      ++counters_.rate_limited[static_cast<std::size_t>(i)];
      s = r;
    }
    const double b = std::fmin(hi, std::fmax(lo, s));  // the box wins over the rate limit
    if (b != s) {
      clamped = true;
      ++counters_.clamped[static_cast<std::size_t>(i)];
      s = b;
    }
    sent(i) = s;
  }
  counters_.clamped_cycles += clamped;
  counters_.rate_limited_cycles += rated;
  out_.limited = clamped || rated;
  out_.sent = sent;
  out_.tau = cfg_.robot_adds_gravity ? VectorQ(sent + g) : sent;
  prev_sent_ = sent;
}

template <int N>
const GuardOutput<N>& CommandGuard<N>::filter(const JointState& x, TickStatus status, const Command& cmd) noexcept {
  if (!measurement_failed_) {
    if (status == TickStatus::Fallback) {
      trip(GuardReason::ControllerFallback, -1, 0.0);
    } else {
      for (int i = 0; i < N; ++i)
        if (!std::isfinite(cmd.tau(i)) || !std::isfinite(cmd.gravity(i))) {
          trip(GuardReason::CommandNonFinite, i, std::numeric_limits<double>::quiet_NaN());
          break;
        }
    }
  }
  measurement_failed_ = false;
  ++counters_.cycles;
  out_.hold = hold_left_ > 0;
  if (out_.hold) {
    --hold_left_;
    ++counters_.hold_cycles;
    VectorQ tau, g;
    hold_torque(x, tau, g);
    apply_limits(tau, g);
  } else {
    apply_limits(cmd.tau, cmd.gravity);
  }
  return out_;
}

template <int N>
const GuardOutput<N>& CommandGuard<N>::hold(const JointState& x) noexcept {
  VectorQ tau, g;
  hold_torque(x, tau, g);
  apply_limits(tau, g);
  out_.hold = true;
  return out_;
}

#define SAFETY_GUARD(n)                                                \
  template const char* validate<n>(const GuardConfig<n>&) noexcept; \
  template class CommandGuard<n>;
SOLVER_JOINT_COUNTS(SAFETY_GUARD)
#undef SAFETY_GUARD

}  // namespace generic

}  // namespace safety
