// Joint-torque disturbance observer: the controller's estimate of the torque its model lacks, for
// offset-free MPC.
//
// The arm is taken to obey the controller's model plus an unknown joint torque d,
//   M(q) a + nle(q, v) = tau + d,
// tau the whole torque applied (what the controller commanded, gravity included). Between two
// measurements x_{k-1}, x_k (interval dt) the one-step prediction error, written as a torque, is
//   r_k = rnea(q_m, v_m, (v_k - v_{k-1}) / dt) - tau_applied,  q_m, v_m the interval's midpoints,
// and the estimate follows it through a first-order filter of bandwidth K (rad/s):
//   d_k = d_{k-1} + gamma (r_k - d_{k-1}),  gamma = 1 - exp(-K dt),
// so that d -> d with time constant 1/K after a step of a constant d. This is the discrete
// generalized-momentum observer (De Luca and Mattone, ICRA 2005; De Luca, Albu-Schaeffer, Haddadin,
// Hirzinger, IROS 2006; Haddadin, De Luca, Albu-Schaeffer, IEEE T-RO 33(6) 2017, Sec. IV): with
// p = M v, M_m (v_k - v_{k-1}) = p_k - p_{k-1} - (M_k - M_{k-1}) v_m, so r_k is the momentum residual
// (p_k - p_{k-1}) / dt - (tau + C^T v - g) to second order in dt, and the observer's dynamics are
// dr/dt = K (d - r). No acceleration is measured: the velocity difference enters with the gain K,
// not 1/dt (noise on v enters the estimate as K M dv).
//
// tau_applied is the command sent delay_ticks + 1 ticks before the measurement x_k (the transport's
// measured-to-applied latency: FRI applies a command one cycle after the measurement it answers).
// Ticks whose applied torque the controller does not know (a fallback, the guard's hold, a gap in the
// measurements) restart the differencing; the estimate is held meanwhile.
//
// Offset-free MPC (Muske and Badgwell, J. Process Control 12, 2002; Pannocchia and Rawlings, AIChE J.
// 49(2), 2003): the OCP's dynamics get d as a constant over the horizon, M a + nle = u + d, with the
// input target shifted to keep the steady state, R |u - (g - d)|^2. With w = u + d that OCP is the
// nominal one in w, so the controller solves the nominal OCP and sends u = w - d (mpc.hpp): at steady
// state (d converged) the arm behaves as the model and the closed loop has no offset from it.
//
// Bounded output: each joint's estimate is clamped to +-max_torque (Saturated); a non-finite residual
// (a non-finite measurement or model) resets the estimate to zero (NonFinite), i.e. the nominal
// controller. update() is noexcept and allocation-free; the ring of commands is sized at creation.
#pragma once

#include <array>
#include <cstdint>
#include <solver/robot_model.hpp>

#include "control/controller.hpp"

namespace control {

inline constexpr int kObserverMaxDelayTicks = 8;

namespace generic {

// The model (parameters) of the observer; off by default (the controller's torque is then untouched).
template <int N>
struct DisturbanceObserverParams {
  using VectorQ = solver::generic::VectorQ<N>;
  static constexpr int kMaxDelayTicks = kObserverMaxDelayTicks;
  bool enabled = false;
  double bandwidth = 20.0;  // K, rad/s: the estimate's time constant is 1/K
  int delay_ticks = 0;      // [0, kMaxDelayTicks]: ticks between a command and the tick it is applied over
  VectorQ max_torque = VectorQ::Constant(10.0);  // N m per joint, > 0: the estimate's bound
  double control_dt = 1e-3;  // s, the measurement period (the differencing restarts on gaps)
};

// nullptr when valid, else the offending field (e.g. "bandwidth").
template <int N>
const char* validate(const DisturbanceObserverParams<N>& p) noexcept;

}  // namespace generic

enum class ObserverStatus {
  Ok,
  Waiting,    // no update: not yet two consecutive measurements with a known applied torque
  Saturated,  // updated, at least one joint clamped to its bound
  NonFinite,  // the residual was not finite: the estimate was reset to zero
};
const char* to_string(ObserverStatus s) noexcept;

struct ObserverStats {
  std::uint64_t updates = 0;
  std::uint64_t waiting = 0;
  std::uint64_t saturated = 0;
  std::uint64_t non_finite = 0;
  std::uint64_t restarts = 0;  // interrupt() calls
};

namespace generic {

template <int N>
class DisturbanceObserver {
 public:
  using VectorQ = solver::generic::VectorQ<N>;
  using DisturbanceObserverParams = generic::DisturbanceObserverParams<N>;
  // Throws std::invalid_argument naming the invalid field. `robot` must outlive the observer.
  DisturbanceObserver(const DisturbanceObserverParams& p, const solver::generic::RobotModel<N>& robot);

  // Estimate zero, history and statistics cleared.
  void reset() noexcept;
  // The measurement of time t: updates the estimate from the previous one (status above).
  ObserverStatus update(double t, const VectorQ& q, const VectorQ& v) noexcept;
  // The whole torque commanded at this tick (after update()).
  void record_command(const VectorQ& tau) noexcept;
  // A tick whose applied torque is unknown: the differencing restarts, the estimate is held.
  void interrupt() noexcept;

  const VectorQ& estimate() const noexcept { return d_; }
  const ObserverStats& stats() const noexcept { return stats_; }
  const DisturbanceObserverParams& params() const noexcept { return p_; }

 private:
  static constexpr int kRing = DisturbanceObserverParams::kMaxDelayTicks + 1;
  ObserverStatus filter(const VectorQ& residual) noexcept;

  DisturbanceObserverParams p_;
  const solver::generic::RobotModel<N>& robot_;
  double gamma_ = 0.0;
  VectorQ d_ = VectorQ::Zero();
  // The last measurement and the commands of the last kRing ticks (newest at head_ - 1).
  bool have_prev_ = false;
  double t_prev_ = 0.0;
  VectorQ q_prev_ = VectorQ::Zero(), v_prev_ = VectorQ::Zero();
  std::array<VectorQ, kRing> commands_{};
  int head_ = 0;
  int known_ = 0;  // consecutive commands recorded since the last interrupt
  ObserverStats stats_;
};

}  // namespace generic

using DisturbanceObserverParams = generic::DisturbanceObserverParams<7>;
using DisturbanceObserver = generic::DisturbanceObserver<7>;
using generic::validate;

}  // namespace control
