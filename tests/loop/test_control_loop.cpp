// The control cycle and the loop with a fake transport, a fake controller and a fake clock: the order
// measurement -> guard -> feedback -> guard -> send -> prepare; nothing sent without a fresh
// measurement; the guard between controller and wire (a fallback or a bad measurement sends the hold,
// never the controller's torque); latency and compute from the clock; counters; the loop's stop on a
// lost link, the phase correction applied to the schedule, the interrupt flag; no allocation.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <iiwa14/dynamics.hpp>
#include <solver/iiwa_robot.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../support/alloc_counter.hpp"
#include "../support/fake_clock.hpp"
#include "loop/control_loop.hpp"
#include "loop/cycle.hpp"

namespace {

using control::VectorQ;
using testing_support::FakeClock;
using testing_support::FakeTime;

const VectorQ kQ0 = (VectorQ() << 0.1, 0.7, 0.0, 0.7, -0.5, 1.5, 0.0).finished();

// What happened, in order ("rx", "feedback", "send", "prepare").
struct Trace {
  std::vector<const char*> events;
  void add(const char* e) {
    if (events.size() < events.capacity()) events.push_back(e);
  }
};

class FakeTransport final : public loop::Transport {
 public:
  FakeTransport(FakeTime& t, Trace& tr) : t_(t), tr_(tr) { script.reserve(64); }
  std::vector<loop::RxStatus> script;  // per cycle; Fresh when exhausted
  std::int64_t rx_delay_ns = 0, send_delay_ns = 0, correction_ns = 0;
  bool commanding = true, adds_gravity = true;
  VectorQ q = kQ0, v = VectorQ::Zero();
  VectorQ last_sent = VectorQ::Constant(NAN);
  int sends = 0, receives = 0;

  const char* name() const noexcept override { return "fake"; }
  std::string describe_start() const override { return "the fake robot"; }
  bool start(double, loop::Measurement& m, std::string&) override { return receive(0, m) == loop::RxStatus::Fresh; }
  std::string describe() const override { return "fake robot"; }
  bool paced_by_robot() const noexcept override { return true; }
  loop::RxStatus receive(std::int64_t, loop::Measurement& m) noexcept override {
    tr_.add("rx");
    t_.now += rx_delay_ns;
    const std::size_t k = static_cast<std::size_t>(receives++);
    const loop::RxStatus s = k < script.size() ? script[k] : loop::RxStatus::Fresh;
    if (s == loop::RxStatus::Fresh) {
      m.t = 1e-3 * static_cast<double>(k);
      m.x = {q, v};
    }
    return s;
  }
  bool send(const VectorQ& tau) noexcept override {
    tr_.add("send");
    t_.now += send_delay_ns;
    last_sent = tau;
    ++sends;
    return commanding;
  }
  bool robot_adds_gravity() const noexcept override { return adds_gravity; }
  bool may_command() const noexcept override { return commanding; }
  std::uint8_t state_code() const noexcept override { return commanding ? 4 : 2; }
  const char* state_name() const noexcept override { return commanding ? "commanding" : "monitoring"; }
  std::int64_t phase_correction_ns() const noexcept override { return correction_ns; }
  loop::TransportCounters counters() const noexcept override { return {}; }
  void report(nlohmann::json& j) const override { j["fake"] = true; }

 private:
  FakeTime& t_;
  Trace& tr_;
};

class FakeController final : public control::Controller {
 public:
  FakeController(FakeTime& t, Trace& tr) : t_(t), tr_(tr) {}
  control::TickStatus status = control::TickStatus::Ok;
  VectorQ extra = VectorQ::Constant(2.0);  // tau - g
  std::int64_t feedback_ns = 5'000, prepare_ns = 50'000;
  int feedbacks = 0, prepares = 0;
  double last_t = NAN;  // the task time of the last feedback

  const char* name() const noexcept override { return "fake"; }
  bool init(const control::JointState&) override { return true; }
  control::TickStatus feedback(double t, const control::JointState& x, control::Command& cmd) noexcept override {
    tr_.add("feedback");
    last_t = t;
    t_.now += feedback_ns;
    ++feedbacks;
    iiwa14::gravity(x.q, cmd.gravity);
    cmd.tau = cmd.gravity + extra;
    return status;
  }
  void prepare() noexcept override {
    tr_.add("prepare");
    t_.now += prepare_ns;
    ++prepares;
  }

 private:
  FakeTime& t_;
  Trace& tr_;
};

struct Rig {
  FakeTime ft;
  Trace trace;
  FakeTransport transport{ft, trace};
  FakeController controller{ft, trace};
  safety::CommandGuard guard;
  loop::Measurement first;
  explicit Rig(safety::GuardConfig g = {}) : guard(with_period(g), solver::iiwa14_limits(), solver::iiwa14_robot()) {
    trace.events.reserve(256);
    std::string e;
    transport.start(0, first, e);
    transport.receives = 0;  // the script starts with the first cycle
    trace.events.clear();
  }
  static safety::GuardConfig with_period(safety::GuardConfig g) {
    g.min_hold_cycles = 1;
    return g;
  }
  rt::WakeResult wake(std::int64_t deadline) {
    rt::WakeResult w;
    w.deadline_ns = w.wake_ns = deadline;
    w.next_deadline_ns = deadline + 1'000'000;
    ft.now = deadline;
    return w;
  }
};

TEST(ControlCycle, RunsTheStepsInOrderAndTimesThem) {
  Rig r;
  r.transport.rx_delay_ns = 3'000;
  r.transport.send_delay_ns = 2'000;
  loop::ControlCycle<FakeClock> cycle(r.transport, r.controller, r.guard, r.first, FakeClock{&r.ft});
  const loop::CycleRecord& rec = cycle.run(r.wake(1'000'000));
  EXPECT_EQ(r.trace.events, (std::vector<const char*>{"rx", "feedback", "send", "prepare"}));
  EXPECT_TRUE(rec.commanded);
  EXPECT_FALSE(rec.hold);
  EXPECT_EQ(rec.rx, loop::RxStatus::Fresh);
  EXPECT_EQ(rec.latency_ns, 5'000 + 2'000);               // feedback + send after the measurement arrived
  EXPECT_EQ(rec.sample.compute_ns, 5'000 + 50'000);       // feedback (+ guard) and preparation
  EXPECT_EQ(rec.sample.io_ns, 3'000 + 2'000);
  EXPECT_EQ(rec.sample.slack_ns, 1'000'000 - 60'000);
  EXPECT_LT((r.transport.last_sent - VectorQ::Constant(2.0)).norm(), 1e-12);  // tau - g on the wire
  for (int j = 0; j < 7; ++j) EXPECT_DOUBLE_EQ(rec.tau_sent[j], 2.0);
  EXPECT_EQ(cycle.counters().commanded, 1u);
}

TEST(ControlCycle, SendsNothingWithoutAFreshMeasurement) {
  Rig r;
  r.transport.script = {loop::RxStatus::None, loop::RxStatus::Lost, loop::RxStatus::Fresh};
  loop::ControlCycle<FakeClock> cycle(r.transport, r.controller, r.guard, r.first, FakeClock{&r.ft});
  cycle.run(r.wake(1'000'000));
  cycle.run(r.wake(2'000'000));
  EXPECT_EQ(r.transport.sends, 0);
  EXPECT_EQ(r.controller.feedbacks, 0);
  EXPECT_EQ(r.controller.prepares, 0);
  const loop::CycleRecord& rec = cycle.run(r.wake(3'000'000));
  EXPECT_EQ(rec.rx, loop::RxStatus::Fresh);
  EXPECT_EQ(r.transport.sends, 1);
  EXPECT_EQ(cycle.counters().fresh, 1u);
  EXPECT_EQ(cycle.counters().lost_cycles, 1u);
}

TEST(ControlCycle, AFallbackSendsTheGuardsHoldNotTheControllersTorque) {
  Rig r;
  r.transport.v = VectorQ::Constant(0.1);
  r.controller.status = control::TickStatus::Fallback;
  r.controller.extra = VectorQ::Constant(50.0);
  loop::ControlCycle<FakeClock> cycle(r.transport, r.controller, r.guard, r.first, FakeClock{&r.ft});
  const loop::CycleRecord& rec = cycle.run(r.wake(1'000'000));
  EXPECT_TRUE(rec.hold);
  EXPECT_EQ(rec.tick, control::TickStatus::Fallback);
  EXPECT_LT((r.transport.last_sent - VectorQ::Constant(-0.5)).norm(), 1e-12);  // -D v, D = 5
  EXPECT_EQ(cycle.counters().fallback_ticks, 1u);
  EXPECT_EQ(cycle.counters().hold_cycles, 1u);
}

TEST(ControlCycle, ABadMeasurementNeverReachesTheController) {
  Rig r;
  r.transport.q(3) = NAN;
  loop::ControlCycle<FakeClock> cycle(r.transport, r.controller, r.guard, r.first, FakeClock{&r.ft});
  const loop::CycleRecord& rec = cycle.run(r.wake(1'000'000));
  EXPECT_EQ(r.controller.feedbacks, 0);
  EXPECT_FALSE(rec.measurement_ok);
  EXPECT_TRUE(rec.hold);
  EXPECT_TRUE(r.transport.last_sent.allFinite());
  EXPECT_EQ(cycle.counters().fallback_ticks, 0u);  // not the controller's failure
  EXPECT_EQ(r.guard.counters().trips, 1u);
}

TEST(ControlCycle, CountsCommandingInterruptions) {
  Rig r;
  loop::ControlCycle<FakeClock> cycle(r.transport, r.controller, r.guard, r.first, FakeClock{&r.ft});
  cycle.run(r.wake(1'000'000));
  r.transport.commanding = false;
  const loop::CycleRecord& rec = cycle.run(r.wake(2'000'000));
  EXPECT_FALSE(rec.commanded);
  cycle.run(r.wake(3'000'000));
  EXPECT_EQ(cycle.counters().commanding_interrupted, 1u);
  EXPECT_EQ(cycle.counters().commanded, 1u);
}

// The robot's time runs 1 ms per cycle; the session takes no commands in cycles 4-8. The task clock the
// controller is ticked with stops at the last commanded measurement and runs again from the second
// commanding measurement after the interruption (the first one ends an interval that began without).
TEST(ControlCycle, TheTaskClockStandsStillWhileTheRobotTakesNoCommands) {
  Rig r;
  loop::ControlCycle<FakeClock> cycle(r.transport, r.controller, r.guard, r.first, FakeClock{&r.ft});
  const std::vector<double> expected_ms = {0, 1, 2, 3, 3, 3, 3, 3, 3, 3, 4, 5};
  for (int k = 0; k < 12; ++k) {
    r.transport.commanding = k < 4 || k > 8;
    const loop::CycleRecord& rec = cycle.run(r.wake(1'000'000 * (k + 1)));
    EXPECT_DOUBLE_EQ(rec.t, 1e-3 * k);
    EXPECT_NEAR(r.controller.last_t, 1e-3 * expected_ms[static_cast<std::size_t>(k)], 1e-12) << "cycle " << k;
    EXPECT_EQ(rec.task_t, r.controller.last_t);
  }
  EXPECT_EQ(r.controller.feedbacks, 12);  // ticked throughout: the plan follows the held arm
  EXPECT_EQ(cycle.counters().task_clock_held, 6u);
  EXPECT_EQ(cycle.counters().commanding_interrupted, 1u);
}

// A run that starts before the robot commands: the task starts with commanding, not with the link.
TEST(ControlCycle, TheTaskClockStartsWhenCommandingStarts) {
  Rig r;
  r.transport.commanding = false;
  loop::ControlCycle<FakeClock> cycle(r.transport, r.controller, r.guard, r.first, FakeClock{&r.ft});
  for (int k = 0; k < 5; ++k) cycle.run(r.wake(1'000'000 * (k + 1)));
  EXPECT_EQ(cycle.task_time(), 0.0);
  r.transport.commanding = true;
  for (int k = 5; k < 8; ++k) cycle.run(r.wake(1'000'000 * (k + 1)));
  EXPECT_NEAR(cycle.task_time(), 2e-3, 1e-12);  // intervals 5->6 and 6->7
  EXPECT_EQ(cycle.counters().commanding_interrupted, 0u);
}

TEST(ControlLoop, RunsItsCyclesAndShiftsTheScheduleByThePhaseCorrection) {
  Rig r;
  r.transport.correction_ns = 10'000;
  loop::ControlCycle<FakeClock> cycle(r.transport, r.controller, r.guard, r.first, FakeClock{&r.ft});
  rt::PeriodicTimer<FakeClock> timer(1'000'000, FakeClock{&r.ft});
  rt::CycleStats stats(rt::CycleStatsConfig{});
  loop::LoopMonitor monitor(2, nullptr);
  loop::LoopOptions o;
  o.max_cycles = 5;
  std::vector<std::int64_t> deadlines;
  deadlines.reserve(8);
  const std::int64_t t0 = r.ft.now;
  const loop::StopReason s = loop::run_control_loop(cycle, timer, stats, monitor, o, [&](const loop::CycleRecord& c) noexcept {
    deadlines.push_back(r.ft.now);
    (void)c;
  });
  EXPECT_EQ(s, loop::StopReason::Completed);
  EXPECT_EQ(stats.cycles(), 5u);
  EXPECT_TRUE(monitor.steady());
  EXPECT_EQ(r.transport.sends, 5);
  // Every deadline is one period plus the accumulated correction after the previous one.
  EXPECT_EQ(timer.next_deadline_ns(), t0 + 6 * 1'000'000 + 5 * 10'000);
}

TEST(ControlLoop, StopsWhenTheLinkStaysLostLongerThanTheTimeout) {
  Rig r;
  r.transport.script.assign(40, loop::RxStatus::Lost);
  loop::ControlCycle<FakeClock> cycle(r.transport, r.controller, r.guard, r.first, FakeClock{&r.ft});
  rt::PeriodicTimer<FakeClock> timer(1'000'000, FakeClock{&r.ft});
  rt::CycleStats stats(rt::CycleStatsConfig{});
  loop::LoopMonitor monitor(0, nullptr);
  loop::LoopOptions o;
  o.max_cycles = 100;
  o.lost_timeout_ns = 10'000'000;
  const loop::StopReason s = loop::run_control_loop(cycle, timer, stats, monitor, o, [](const loop::CycleRecord&) noexcept {});
  EXPECT_EQ(s, loop::StopReason::ConnectionLost);
  EXPECT_EQ(stats.cycles(), 11u);  // lost for more than 10 ms after the start
  EXPECT_EQ(r.transport.sends, 0);
}

TEST(ControlLoop, StopsOnRequestAndAllocatesNothing) {
  Rig r;
  loop::ControlCycle<FakeClock> cycle(r.transport, r.controller, r.guard, r.first, FakeClock{&r.ft});
  rt::PeriodicTimer<FakeClock> timer(1'000'000, FakeClock{&r.ft});
  rt::CycleStats stats(rt::CycleStatsConfig{});
  loop::LoopMonitor monitor(0, nullptr);
  std::atomic<bool> stop{false};
  loop::LoopOptions o;
  o.max_cycles = 1000;
  o.stop = &stop;
  long n = 0;
  loop::StopReason s{};
  const auto allocs = testing_support::allocations_during([&] {
    s = loop::run_control_loop(cycle, timer, stats, monitor, o, [&](const loop::CycleRecord&) noexcept {
      if (++n == 300) stop.store(true);
    });
  });
  EXPECT_EQ(s, loop::StopReason::Interrupted);
  EXPECT_EQ(n, 300);
  EXPECT_EQ(allocs, 0u);
}

TEST(Health, TheVerdictNamesEveryReasonAndFailsOnlyForALostRun) {
  loop::HealthCounts h;
  h.cycles = 9990;
  h.deadline_misses = 10;  // 10 of 10000 periods: 0.1 %, allowed
  EXPECT_EQ(loop::judge(h, {}).status, loop::RunStatus::Ok);
  EXPECT_TRUE(loop::judge(h, {}).reasons.empty());
  h.deadline_misses = 11;
  EXPECT_EQ(loop::judge(h, {}).status, loop::RunStatus::Degraded);
  h.deadline_misses = 0;
  h.guard_trips = 2;
  h.commanding_interrupted = 1;
  const loop::Verdict v = loop::judge(h, {});
  EXPECT_EQ(v.status, loop::RunStatus::Degraded);
  ASSERT_EQ(v.reasons.size(), 2u);
  EXPECT_EQ(v.reasons[0], "1 commanding interruptions");
  EXPECT_EQ(v.reasons[1], "2 guard trips");
  h.stop = loop::StopReason::ConnectionLost;
  EXPECT_EQ(loop::judge(h, {}).status, loop::RunStatus::Failed);
  h = {};
  h.never_commanded = true;
  EXPECT_EQ(loop::judge(h, {}).status, loop::RunStatus::Failed);
  h = {};
  h.robot_safety_stops = 1;  // the robot stopped the arm: the run could not do its job
  const loop::Verdict stop = loop::judge(h, {});
  EXPECT_EQ(stop.status, loop::RunStatus::Failed);
  ASSERT_EQ(stop.reasons.size(), 1u);
  EXPECT_NE(stop.reasons[0].find("robot safety stop"), std::string::npos);
  h = {};
  h.stop = loop::StopReason::Interrupted;  // a healthy run stopped by the user
  EXPECT_EQ(loop::judge(h, {}).status, loop::RunStatus::Ok);
}

}  // namespace
