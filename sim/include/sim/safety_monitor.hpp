// The simulated robot's safety controller: the limits KUKA's controller enforces on the LBR iiwa, and
// its reaction. KUKA's Sunrise safety stops the arm when a joint leaves its position range (axis limit),
// moves faster than its velocity limit (axis velocity monitoring) or is commanded a torque beyond the
// joint's limit; the stop brakes the arm (a STOP 1: braking, then drives off with the brakes closed),
// the FRI session leaves COMMANDING_ACTIVE and robot info reports the safety state. KUKA's controller
// code is not public: this is the model (the limits are the URDF's, from the generated constants of the
// simulated robot, robots/registry.hpp; the iiwa 14 by default):
//
//   position  q_i < q_lower,i  or  q_i > q_upper,i          (the true joint position)
//   velocity  |v_i| > v_max,i                              (the true joint velocity)
//   torque    |tau_cmd,i| > effort,i, or tau_cmd,i not finite (the commanded torque as received, gravity
//             excluded: what the client put on the wire; the motor's own saturation is separate)
//
// Modes: Enforce (a violation latches the stop: every later command is ignored, the arm brakes with
// tau = g(q) - braking_damping v, saturated at the effort limits, until every joint is below
// standstill_velocity; then the brakes hold it), Observe (violations are counted and reported, the arm
// is not stopped: "would-be safety stops", for the simulated closed loop of the experiments), Off.
// A violation *episode* is one (joint, limit) entering violation; it ends when that joint is back
// within that limit. Counted per limit, the first and the last episode kept with tick, time, joint,
// value and limit. noexcept and allocation-free.
#pragma once

#include <array>
#include <cstdint>
#include <solver/robot_model.hpp>
#include <string_view>

namespace sim {

enum class SafetyMode : std::uint8_t { Off, Observe, Enforce };
const char* to_string(SafetyMode m) noexcept;
bool parse_safety_mode(std::string_view text, SafetyMode& out) noexcept;  // off | observe | enforce

enum class LimitKind : std::uint8_t { None, Position, Velocity, Torque };
inline constexpr int kNumLimitKinds = 4;
const char* to_string(LimitKind k) noexcept;  // none, position, velocity, torque

struct SafetyConfig {
  SafetyMode mode = SafetyMode::Enforce;
  double braking_damping = 50.0;      // N m s / rad: the stop's braking torque -D v
  double standstill_velocity = 0.01;  // rad/s on every joint: the brakes close
};

struct SafetyEvent {
  long tick = -1;  // the robot tick at which it was found (-1: none)
  double t = 0.0;  // s
  int joint = -1;  // 0-based
  LimitKind kind = LimitKind::None;
  double value = 0.0;  // rad, rad/s or N m (NaN for a non-finite torque)
  double limit = 0.0;  // the limit it violated (the bound on that side)
};

struct SafetyCounters {
  std::uint64_t episodes = 0;                            // violations (would-be stops in Observe)
  std::array<std::uint64_t, kNumLimitKinds> by_kind{};   // episodes per LimitKind
  std::uint64_t violation_ticks = 0;                     // ticks with at least one joint out of a limit
  std::uint64_t stops = 0;                               // Enforce: stops (0 or 1: the stop latches)
  SafetyEvent first, last;                               // episodes
  SafetyEvent stop;                                      // the episode that stopped the arm
  long stop_tick = -1, brakes_tick = -1;                 // when the arm was stopped / the brakes closed
};

namespace generic {

// Of an N-joint arm.
template <int N>
class SafetyMonitor {
 public:
  using VectorQ = solver::generic::VectorQ<N>;
  // The limits of the robot it watches (default: the iiwa 14's).
  explicit SafetyMonitor(const SafetyConfig& c = {})
    requires(N == 7);
  SafetyMonitor(const SafetyConfig& c, const solver::generic::JointLimits<N>& limits) noexcept
      : cfg_(c), limits_(limits) {}

  // The command about to be applied at `tick` (before the integration of that tick).
  void check_command(const VectorQ& tau_cmd, long tick, double t) noexcept;
  // The state reached at the end of `tick`.
  void check_state(const VectorQ& q, const VectorQ& v, long tick, double t) noexcept;
  // The braking torque of a stopped arm (gravity excluded), saturated so that g + it stays within effort.
  void braking_torque(const VectorQ& v, const VectorQ& g, VectorQ& tau_cmd) const noexcept;
  // Called after each tick of a stopped arm: closes the brakes at standstill.
  void update_brakes(const VectorQ& v, long tick) noexcept;

  void reset() noexcept;  // clears the stop, the episodes in progress and the counters

  bool stopped() const noexcept { return stopped_; }
  bool brakes_closed() const noexcept { return brakes_; }
  const SafetyCounters& counters() const noexcept { return counters_; }
  const SafetyConfig& config() const noexcept { return cfg_; }

 private:
  // One (joint, kind) this tick: in violation or not; a new episode when it was not before.
  void observe(int joint, LimitKind kind, bool violated, double value, double limit, long tick, double t) noexcept;
  void end_tick(long tick) noexcept;

  SafetyConfig cfg_;
  solver::generic::JointLimits<N> limits_;
  SafetyCounters counters_;
  std::array<std::array<bool, N>, kNumLimitKinds> active_{};
  bool any_this_tick_ = false;
  long counted_tick_ = -1;  // the last tick counted in violation_ticks
  bool stopped_ = false, brakes_ = false;
};

}  // namespace generic

using SafetyMonitor = generic::SafetyMonitor<7>;

}  // namespace sim
