// One control cycle, the same for every transport and every program that controls an arm:
//
//   wake-up (PeriodicTimer) -> receive the measurement of this cycle (Transport)
//     -> guard: may the controller use it? (CommandGuard::check_measurement)
//     -> controller feedback: the command (Controller::feedback)
//     -> guard: the command for the wire, or the damped hold (CommandGuard::filter)
//     -> send (Transport::send)
//     -> controller preparation for the next cycle (Controller::prepare)
//     -> the cycle's record (statistics, log)
//
// Nothing is sent in a cycle without a fresh measurement (the robot's own timeout and safe reaction
// cover a silent controller). The time from the measurement's arrival to the command on the wire is
// recorded per cycle (latency_ns), and to the command handed to send() (ready_ns: what the controller
// and the guard take; SimTransport's send() also steps the simulated arm). Clock: rt/clock.hpp's concept (a fake one in tests).
// run() is noexcept and allocation-free.
//
// The task clock (the t the controller's time-varying task is evaluated at) runs with the robot's time
// only while the robot takes commands: from one fresh measurement to the next when the session accepted
// torques at both. It stands still while it does not (before commanding starts, a session interrupted by
// a timeout or a quality drop, a robot restarting, a safety stop), so after an interruption the task
// resumes at the phase where the arm was held instead of one the arm would have to catch up with (a
// task clock that ran on through a 60 ms interruption makes the closed-loop MPC drive A5 past its
// velocity limit to catch up, and the robot makes a safety stop). The controller keeps being ticked while it stands
// still (closed loop: re-planned from the held arm), so its first command after the interruption comes
// from a plan that starts there.
#pragma once

#include <safety/command_guard.hpp>
#include <control/controller.hpp>
#include <cstdint>
#include <rt/cycle_stats.hpp>
#include <rt/periodic.hpp>

#include "loop/transport.hpp"

namespace loop {

namespace generic {

// One cycle as the log and the statistics see it (trivially copyable: it goes through the SPSC ring).
template <int N>
struct CycleRecord {
  std::uint64_t cycle = 0;
  double t = 0.0;                   // robot time of the measurement (the last one if not fresh)
  double task_t = 0.0;              // the task clock the controller was ticked with (see above)
  rt::CycleSample sample;           // wake-up, compute (feedback + prepare), I/O, slack, missed
  std::int64_t latency_ns = 0;      // measurement in -> command out, send() returned (0 when not ticked)
  std::int64_t ready_ns = 0;        // measurement in -> command ready for send() (guard, feedback, guard)
  std::int64_t phase_shift_ns = 0;  // the transport's correction of the schedule after this cycle
  RxStatus rx = RxStatus::None;
  bool measurement_ok = false;      // the guard let the controller use the measurement
  bool commanded = false;           // a torque command went out
  bool hold = false;                // the guard sent the damped hold
  bool limited = false;             // the guard's box or rate limit changed the torque
  bool budget_cut = false;          // the controller's compute budget cut its preparation
  control::TickStatus tick = control::TickStatus::Ok;  // the controller's (Fallback when not ticked)
  std::uint8_t state = 0;           // the transport's session state code
  double q[N] = {};         // the measurement (the last fresh one)
  double v[N] = {};
  double tau_sent[N] = {};  // the command on the wire
};

}  // namespace generic

struct CycleCounters {
  std::uint64_t cycles = 0;
  std::uint64_t fresh = 0;        // cycles with a fresh measurement
  std::uint64_t commanded = 0;    // cycles that sent a torque command
  std::uint64_t fallback_ticks = 0;  // the controller was ticked and returned Fallback
  std::uint64_t hold_cycles = 0;  // the guard sent the damped hold
  std::uint64_t lost_cycles = 0;  // receive() said Lost
  std::uint64_t commanding_interrupted = 0;  // a commanding session was lost or left
  std::uint64_t budget_cuts = 0;  // the controller's budget cut its work (the best available policy used)
  std::uint64_t task_clock_held = 0;  // fresh cycles at which the task clock stood still (not commanding)
};

namespace generic {

template <int N, class Clock = rt::MonotonicClock>
class ControlCycle {
 public:
  using Transport = generic::Transport<N>;
  using Measurement = generic::Measurement<N>;
  using CycleRecord = generic::CycleRecord<N>;
  using Controller = control::generic::Controller<N>;
  using CommandGuard = safety::generic::CommandGuard<N>;
  ControlCycle(Transport& transport, Controller& controller, CommandGuard& guard,
               const Measurement& first, Clock clock = Clock{}) noexcept
      : transport_(transport),
        controller_(controller),
        guard_(guard),
        clock_(clock),
        meter_(clock),
        m_(first),
        was_commanding_(transport.may_command()),
        task_t_(first.t),
        last_fresh_t_(first.t) {}

  const CycleRecord& run(const rt::WakeResult& w) noexcept {
    meter_.begin(w);
    rec_ = CycleRecord{};
    rec_.cycle = counters_.cycles++;
    rec_.rx = transport_.receive(w.deadline_ns, m_);
    const std::int64_t rx_ns = clock_.now_ns();
    if (rec_.rx == RxStatus::Fresh) {
      ++counters_.fresh;
      advance_task_clock();
      command(rx_ns);
    } else if (rec_.rx == RxStatus::Lost) {
      ++counters_.lost_cycles;
    }
    if (was_commanding_ && !transport_.may_command()) ++counters_.commanding_interrupted;
    was_commanding_ = transport_.may_command();
    finish();
    return rec_;
  }

  const CycleCounters& counters() const noexcept { return counters_; }
  const Measurement& measurement() const noexcept { return m_; }  // the latest fresh one
  double task_time() const noexcept { return task_t_; }

 private:
  void command(std::int64_t rx_ns) noexcept {
    control::TickStatus st = control::TickStatus::Fallback;
    meter_.compute_begin();
    const bool usable = guard_.check_measurement(m_.x);
    if (usable) st = controller_.feedback(task_t_, m_.x, cmd_);
    const safety::generic::GuardOutput<N>& out = guard_.filter(m_.x, st, cmd_);
    meter_.compute_end();
    rec_.ready_ns = clock_.now_ns() - rx_ns;
    rec_.commanded = transport_.send(out.sent);
    rec_.latency_ns = clock_.now_ns() - rx_ns;
    meter_.compute_begin();
    controller_.prepare();
    meter_.compute_end();
    rec_.budget_cut = controller_.last_budget_cut();
    counters_.budget_cuts += rec_.budget_cut;
    rec_.measurement_ok = usable;
    rec_.tick = st;
    rec_.hold = out.hold;
    rec_.limited = out.limited;
    counters_.commanded += rec_.commanded;
    counters_.fallback_ticks += usable && st == control::TickStatus::Fallback;
    counters_.hold_cycles += out.hold;
    for (int j = 0; j < N; ++j) rec_.tau_sent[j] = out.sent(j);
  }

  // The task clock (see above): advanced over the interval since the last fresh measurement when the
  // robot took commands at both ends of it.
  void advance_task_clock() noexcept {
    if (was_commanding_ && transport_.may_command())
      task_t_ += m_.t - last_fresh_t_;
    else
      ++counters_.task_clock_held;
    last_fresh_t_ = m_.t;
  }

  void finish() noexcept {
    rec_.t = m_.t;
    rec_.task_t = task_t_;
    rec_.state = transport_.state_code();
    rec_.phase_shift_ns = transport_.phase_correction_ns();
    for (int j = 0; j < N; ++j) {
      rec_.q[j] = m_.x.q(j);
      rec_.v[j] = m_.x.v(j);
    }
    rec_.sample = meter_.end();
  }

  Transport& transport_;
  Controller& controller_;
  CommandGuard& guard_;
  Clock clock_;
  rt::BasicCycleMeter<Clock> meter_;
  Measurement m_;
  control::generic::Command<N> cmd_;
  CycleRecord rec_;
  CycleCounters counters_;
  bool was_commanding_ = false;
  double task_t_ = 0.0;        // the task clock
  double last_fresh_t_ = 0.0;  // robot time of the last fresh measurement
};

}  // namespace generic

// The 7-joint names.
using CycleRecord = generic::CycleRecord<7>;
template <class Clock = rt::MonotonicClock>
using ControlCycle = generic::ControlCycle<7, Clock>;

}  // namespace loop
