// SafetyMonitor: the simulated robot's limit checks, episodes and the latched stop; the model is in
// sim/safety_monitor.hpp.
#include "sim/safety_monitor.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <limits>
#include <robots/registry.hpp>

namespace sim {

namespace {
// In enumerator order.
constexpr const char* kSafetyModeNames[] = {"off", "observe", "enforce"};
constexpr const char* kLimitKindNames[] = {"none", "position", "velocity", "torque"};
static_assert(std::size(kLimitKindNames) == kNumLimitKinds);
}  // namespace

const char* to_string(SafetyMode m) noexcept {
  const auto i = static_cast<std::size_t>(m);
  return i < std::size(kSafetyModeNames) ? kSafetyModeNames[i] : "unknown";
}

const char* to_string(LimitKind k) noexcept {
  const auto i = static_cast<std::size_t>(k);
  return i < std::size(kLimitKindNames) ? kLimitKindNames[i] : "unknown";
}

bool parse_safety_mode(std::string_view text, SafetyMode& out) noexcept {
  const auto* found = std::find(std::begin(kSafetyModeNames), std::end(kSafetyModeNames), text);
  if (found == std::end(kSafetyModeNames)) return false;
  out = static_cast<SafetyMode>(found - std::begin(kSafetyModeNames));
  return true;
}

namespace generic {

template <int N>
SafetyMonitor<N>::SafetyMonitor(const SafetyConfig& c)
  requires(N == 7)
    : SafetyMonitor(c, robots::iiwa14().arm<7>().limits) {}

template <int N>
void SafetyMonitor<N>::reset() noexcept {
  counters_ = SafetyCounters{};
  for (auto& k : active_) k.fill(false);
  any_this_tick_ = false;
  counted_tick_ = -1;
  stopped_ = brakes_ = false;
}

template <int N>
void SafetyMonitor<N>::observe(int joint, LimitKind kind, bool violated, double value, double limit, long tick,
                            double t) noexcept {
  bool& active = active_[static_cast<std::size_t>(kind)][static_cast<std::size_t>(joint)];
  if (!violated) {
    active = false;
    return;
  }
  any_this_tick_ = true;
  if (active) return;  // the episode goes on
  active = true;
  const SafetyEvent e{tick, t, joint, kind, value, limit};
  if (counters_.episodes == 0) counters_.first = e;
  counters_.last = e;
  ++counters_.episodes;
  ++counters_.by_kind[static_cast<std::size_t>(kind)];
  if (cfg_.mode == SafetyMode::Enforce && !stopped_) {
    stopped_ = true;
    ++counters_.stops;
    counters_.stop = e;
    counters_.stop_tick = tick;
  }
}

template <int N>
void SafetyMonitor<N>::end_tick(long tick) noexcept {
  if (any_this_tick_ && counted_tick_ != tick) {
    ++counters_.violation_ticks;
    counted_tick_ = tick;
  }
  any_this_tick_ = false;
}

template <int N>
void SafetyMonitor<N>::check_command(const VectorQ& tau_cmd, long tick, double t) noexcept {
  if (cfg_.mode == SafetyMode::Off || stopped_) return;  // a stopped arm ignores its commands
  for (int i = 0; i < N; ++i) {
    const double lim = limits_.effort[static_cast<std::size_t>(i)];
    const double v = tau_cmd(i);
    const bool bad = !std::isfinite(v) || std::fabs(v) > lim;
    observe(i, LimitKind::Torque, bad, std::isfinite(v) ? v : std::numeric_limits<double>::quiet_NaN(),
            v < 0 ? -lim : lim, tick, t);
  }
  end_tick(tick);
}

template <int N>
void SafetyMonitor<N>::check_state(const VectorQ& q, const VectorQ& v, long tick, double t) noexcept {
  if (cfg_.mode == SafetyMode::Off) return;
  for (int i = 0; i < N; ++i) {
    const auto j = static_cast<std::size_t>(i);
    const double lo = limits_.q_lower[j], hi = limits_.q_upper[j];
    observe(i, LimitKind::Position, !(q(i) >= lo && q(i) <= hi), q(i), q(i) < lo ? lo : hi, tick, t);
    const double vmax = limits_.v_max[j];
    observe(i, LimitKind::Velocity, !(std::fabs(v(i)) <= vmax), v(i), v(i) < 0 ? -vmax : vmax, tick, t);
  }
  end_tick(tick);
}

template <int N>
void SafetyMonitor<N>::braking_torque(const VectorQ& v, const VectorQ& g, VectorQ& tau_cmd) const noexcept {
  for (int i = 0; i < N; ++i) {
    const double lim = limits_.effort[static_cast<std::size_t>(i)];
    const double brake = std::isfinite(v(i)) ? -cfg_.braking_damping * v(i) : 0.0;
    tau_cmd(i) = std::fmin(lim - g(i), std::fmax(-lim - g(i), brake));
  }
}

template <int N>
void SafetyMonitor<N>::update_brakes(const VectorQ& v, long tick) noexcept {
  if (!stopped_ || brakes_) return;
  if ((v.array().abs() < cfg_.standstill_velocity).all()) {
    brakes_ = true;
    counters_.brakes_tick = tick;
  }
}

#define SIM_SAFETY(n) template class SafetyMonitor<n>;
SOLVER_JOINT_COUNTS(SIM_SAFETY)
#undef SIM_SAFETY

}  // namespace generic

}  // namespace sim
