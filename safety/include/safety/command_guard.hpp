// The command guard: the one safety layer between a controller and the wire (as libfranka's and
// ros2_control's limit layers are). Every cycle:
//   1. check_measurement(x): the measured state must be usable before a controller sees it:
//        finite q and v;  q_lower - margin <= q <= q_upper + margin;  |v| <= velocity_factor * v_max.
//      A failure is a trip (the controller is not ticked with that state).
//   2. filter(...): the command that goes to the transport. A trip (this cycle's measurement, a
//      controller Fallback, a non-finite command) switches to the damped hold, tau = g(q) - D v
//      (safety/damped_hold.hpp), held for at least min_hold_cycles; otherwise the controller's whole
//      torque. Either way the result then passes the limits, in this order:
//        box:   |tau_i| <= L_i, L = the URDF effort limits or the task's tighter torque_limit;
//               where the robot adds gravity itself the wire carries tau - g, and |tau_i - g_i| <= L_i too;
//        rate:  |tau_i - tau_prev,i| <= torque_rate_limit * period (the previous cycle's sent torque);
//      so every command that leaves the guard is finite and within every limit (box and rate), the
//      damped hold included. Clamping is counted per joint (`clamped`, `rate_limited`), not a trip.
// Every trip is counted by reason and the first and last are kept with the joint and the value.
// The guard is configured from the robot (its model for g(q), its URDF limits) and the task (guard
// section). noexcept and allocation-free after construction; one real-time thread owns it.
// Generic over the robot's joint count N (namespace generic; the names without N are the 7-joint ones).
#pragma once

#include <array>
#include <cstdint>
#include <solver/robot_model.hpp>

#include <control/controller.hpp>

namespace safety {

using control::TickStatus;

namespace generic {

template <int N>
struct GuardConfig {
  using VectorQ = solver::generic::VectorQ<N>;
  VectorQ torque_limit = VectorQ::Constant(1e300);  // N m; the effective limit is min(this, URDF effort)
  double torque_rate_limit = 2e4;    // N m / s on the whole torque (per joint)
  double position_margin = 0.05;     // rad a measured position may be beyond its URDF limit
  double velocity_factor = 1.5;      // measured |v| above this times the URDF velocity limit trips
  double hold_damping = 5.0;         // N m s / rad, the damped hold -D v
  int min_hold_cycles = 10;          // a trip holds at least this many cycles (also the first)
  double period_s = 1e-3;            // the control period (for the rate limit)
  bool robot_adds_gravity = true;    // the wire carries tau - g (FRI) or tau (a bus of drives)
};

// nullptr when valid, else the offending field.
template <int N>
const char* validate(const GuardConfig<N>& c) noexcept;

}  // namespace generic

enum class GuardReason : std::uint8_t {
  None,
  MeasurementNonFinite,  // q or v of the measurement is NaN/Inf
  PositionOutOfRange,    // a joint beyond its position limit plus the margin
  VelocityOutOfRange,    // a joint faster than velocity_factor x its limit
  ControllerFallback,    // the controller could not compute a command
  CommandNonFinite,      // the controller's command is NaN/Inf
};
inline constexpr int kNumGuardReasons = 6;
const char* to_string(GuardReason r) noexcept;

struct GuardEvent {
  std::uint64_t cycle = 0;
  int joint = -1;  // 0-based; -1: not joint-specific (a controller fallback)
  GuardReason reason = GuardReason::None;
  double value = 0.0;  // the offending value (rad, rad/s, N m; NaN for non-finite)
};

namespace generic {

template <int N>
struct GuardCounters {
  std::uint64_t cycles = 0;        // filter() calls
  std::uint64_t trips = 0;         // cycles a new reason to hold was found
  std::array<std::uint64_t, kNumGuardReasons> trips_by_reason{};
  std::uint64_t hold_cycles = 0;   // cycles the damped hold was sent
  std::uint64_t clamped_cycles = 0, rate_limited_cycles = 0;
  std::array<std::uint64_t, N> clamped{}, rate_limited{};  // per joint
  GuardEvent first_trip, last_trip;
};

template <int N>
struct GuardOutput {
  using VectorQ = solver::generic::VectorQ<N>;
  bool hold = false;          // the damped hold was sent
  bool limited = false;       // the box or the rate limit changed the torque
  VectorQ tau = VectorQ::Zero();   // whole torque after the limits
  VectorQ sent = VectorQ::Zero();  // what goes on the wire (tau - g or tau)
};

template <int N>
class CommandGuard {
 public:
  using VectorQ = solver::generic::VectorQ<N>;
  using JointState = control::generic::JointState<N>;
  using Command = control::generic::Command<N>;
  using GuardConfig = generic::GuardConfig<N>;
  using GuardCounters = generic::GuardCounters<N>;
  using GuardOutput = generic::GuardOutput<N>;
  // Throws std::invalid_argument naming the field for an invalid config or limits.
  CommandGuard(const GuardConfig& c, const solver::generic::JointLimits<N>& limits,
               const solver::generic::RobotModel<N>& robot);

  // Step 1: may the controller use this measurement? false = a trip (recorded); call filter next.
  bool check_measurement(const JointState& x) noexcept;
  // Step 2: the command for the wire. `status` / `cmd` are the controller's (ignored when the
  // measurement check failed this cycle). Advances the cycle count.
  const GuardOutput& filter(const JointState& x, TickStatus status, const Command& cmd) noexcept;
  // The damped hold through the limits, without a controller (no trip counted): start-up, stops.
  const GuardOutput& hold(const JointState& x) noexcept;
  // Forget the previous torque (the next rate limit starts from zero torque on the wire).
  void reset() noexcept;

  const VectorQ& torque_limit() const noexcept { return limit_; }  // effective L
  const GuardCounters& counters() const noexcept { return counters_; }
  const GuardConfig& config() const noexcept { return cfg_; }
  bool holding() const noexcept { return hold_left_ > 0; }

 private:
  void trip(GuardReason r, int joint, double value) noexcept;
  void apply_limits(const VectorQ& tau_in, const VectorQ& g) noexcept;
  void hold_torque(const JointState& x, VectorQ& tau, VectorQ& g) noexcept;

  GuardConfig cfg_;
  const solver::generic::RobotModel<N>& robot_;
  VectorQ q_lower_, q_upper_, v_max_, limit_;
  GuardCounters counters_;
  GuardOutput out_;
  VectorQ prev_sent_ = VectorQ::Zero();
  VectorQ last_good_q_ = VectorQ::Zero();
  bool have_good_q_ = false;
  bool measurement_failed_ = false;
  int hold_left_ = 0;
};

}  // namespace generic

// The 7-joint names.
using control::Command;
using control::JointState;
using control::VectorQ;
using GuardConfig = generic::GuardConfig<7>;
using GuardCounters = generic::GuardCounters<7>;
using GuardOutput = generic::GuardOutput<7>;
using CommandGuard = generic::CommandGuard<7>;
using generic::validate;

}  // namespace safety
