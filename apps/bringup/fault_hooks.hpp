// Faults injected inside the controller, for the fault campaign (tools/faults, `make faults`) and the
// tests: iiwa-mpc-bringup --inject-fault, never the deployable iiwa-mpc, never on a robot. Two
// decorators wrap the real parts and change nothing outside the fault's window:
//   FaultInjectingController (a control::Controller around the real one):
//     nan    the controller's command is NaN (a solver that diverged without noticing) and its status Ok:
//            the command guard must catch it (CommandNonFinite: damped hold);
//     stall  feedback() spins `ms` before returning (a compute stall longer than the period): the loop
//            misses deadlines, the robot sees late or no answers;
//   FaultInjectingTransport (a loop::Transport around the real one):
//     spike  the fresh measurement of joint `joint` is offset by `rad`, and its velocity by rad / period
//            (what a raw finite difference makes of a one-sample spike): the guard's measurement check
//            must catch it before the controller uses it.
// A fault acts in every cycle whose measurement time t (s, robot time since the first message) is in
// [start, start + dur); without dur, in the first such cycle only.
// Specs, in the project's fault grammar (shell/fault_spec.hpp):
//   nan,start=2,dur=0.05             NaN commands for 50 ms from t = 2 s
//   stall,start=2,ms=20              one 20 ms stall at t = 2 s (ms: 0 < ms <= 10000, default 5)
//   stall,start=2,dur=0.5,ms=3       3 ms in every cycle for 0.5 s
//   spike,start=2,rad=0.3,joint=4    one 0.3 rad spike on A4 at 2 s (joint 1..N of the robot's N joints,
//                                    default 4; rad default 0.3)
// Both decorators add their counts to the report's test_hook section. noexcept and allocation-free in
// the loop. Generic over the robot's joint count N (namespace generic, instantiated for
// SOLVER_JOINT_COUNTS; the names without N are the 7-joint ones).
#pragma once

#include <control/controller.hpp>
#include <cstdint>
#include <loop/forwarding_transport.hpp>
#include <memory>
#include <string>
#include <vector>

namespace bringup {

enum class InjectedFault : std::uint8_t { SolverNan, ComputeStall, MeasurementSpike };
const char* to_string(InjectedFault f) noexcept;  // nan, stall, spike

struct HookFault {
  InjectedFault kind = InjectedFault::SolverNan;
  double start_s = 0.0;
  double duration_s = 0.0;  // 0: one cycle
  double value = 0.0;       // stall: ms; spike: rad
  int joint = 3;            // spike: 0-based
  std::string text;         // as given
  bool active(double t, bool& fired_once) const noexcept;
};

// false + error (naming the spec and the key) for a bad spec, a spike's joint outside 1..joints included
// (`joints`: the robot's joint count).
bool parse_hook_fault(const std::string& text, int joints, HookFault& out, std::string& error);

struct InjectionCounters {
  std::uint64_t nan_ticks = 0, stall_ticks = 0, spikes = 0;
};

namespace generic {

template <int N>
class FaultInjectingController final : public control::generic::Controller<N> {
 public:
  using Controller = control::generic::Controller<N>;
  using JointState = control::generic::JointState<N>;
  using Command = control::generic::Command<N>;
  FaultInjectingController(std::unique_ptr<Controller> inner, std::vector<HookFault> faults);
  const char* name() const noexcept override { return inner_->name(); }
  bool init(const JointState& x0) override { return inner_->init(x0); }
  control::TickStatus feedback(double t, const JointState& x, Command& cmd) noexcept override;
  void prepare() noexcept override { inner_->prepare(); }
  bool last_budget_cut() const noexcept override { return inner_->last_budget_cut(); }
  void report(nlohmann::json& section) const override;

  const InjectionCounters& counters() const noexcept { return counters_; }

 private:
  std::unique_ptr<Controller> inner_;
  std::vector<HookFault> faults_;
  std::vector<char> fired_;  // per fault: a one-cycle fault fired already
  InjectionCounters counters_;
};

template <int N>
class FaultInjectingTransport final : public loop::generic::ForwardingTransport<N> {
 public:
  using Transport = loop::generic::Transport<N>;
  using Measurement = loop::generic::Measurement<N>;
  FaultInjectingTransport(std::unique_ptr<Transport> inner, std::vector<HookFault> faults, double period_s);
  loop::RxStatus receive(std::int64_t deadline_ns, Measurement& m) noexcept override;
  void report(nlohmann::json& report) const override;

  const InjectionCounters& injected() const noexcept { return counters_; }

 private:
  std::vector<HookFault> faults_;
  std::vector<char> fired_;
  double period_s_;
  InjectionCounters counters_;
};

}  // namespace generic

using FaultInjectingController = generic::FaultInjectingController<7>;
using FaultInjectingTransport = generic::FaultInjectingTransport<7>;

}  // namespace bringup
