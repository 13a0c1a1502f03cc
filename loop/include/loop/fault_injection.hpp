// TEST HOOK -- faults injected inside the controller, for the fault campaign (tools/faults, `make
// faults`) and the tests. iiwa-mpc enables it only with --inject-fault (listed under "Test hooks" in
// its --help); never use it on a robot. Two decorators wrap the real parts and change nothing outside
// the fault's window:
//   FaultInjectingController (a control::Controller around the real one):
//     nan    the controller's command is NaN (a solver that diverged without noticing) and its status Ok:
//            the command guard must catch it (CommandNonFinite: damped hold);
//     stall  feedback() spins `value` ms before returning (a compute stall longer than the period): the
//            loop misses deadlines, the robot sees late or no answers;
//   FaultInjectingTransport (a loop::Transport around the real one):
//     spike  the fresh measurement of joint `joint` is offset by `value` rad, and its velocity by
//            value / period (what a raw finite difference makes of a one-sample spike): the guard's
//            measurement check must catch it before the controller uses it.
// A fault acts in every cycle whose measurement time t (s, robot time since the first message) is in
// [start, start + duration); duration 0 = the first such cycle only.
// Spec (the --inject-fault value): KIND@START[+DURATION][:VALUE[:JOINT]]
//   nan@2.0+0.05      NaN commands for 50 ms from t = 2 s
//   stall@2.0:20      one 20 ms stall at t = 2 s        stall@2.0+0.5:3   3 ms in every cycle for 0.5 s
//   spike@2.0:0.3:4   one 0.3 rad spike on A4 at 2 s    (JOINT 1..7, default 4; VALUE default 0.3 rad)
// noexcept and allocation-free in the loop.
#pragma once

#include <control/controller.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "loop/transport.hpp"

namespace loop {

enum class InjectedFault : std::uint8_t { SolverNan, ComputeStall, MeasurementSpike };
const char* to_string(InjectedFault f) noexcept;  // nan, stall, spike

struct FaultSpec {
  InjectedFault kind = InjectedFault::SolverNan;
  double start_s = 0.0;
  double duration_s = 0.0;  // 0: one cycle
  double value = 0.0;       // stall: ms; spike: rad
  int joint = 3;            // spike: 0-based
  std::string text;         // as given
  bool active(double t, bool& fired_once) const noexcept;
};

// false + why (naming the part) for a bad spec.
bool parse_fault_spec(const std::string& text, FaultSpec& out, std::string& error);

struct InjectionCounters {
  std::uint64_t nan_ticks = 0, stall_ticks = 0, spikes = 0;
};

class FaultInjectingController final : public control::Controller {
 public:
  FaultInjectingController(std::unique_ptr<control::Controller> inner, std::vector<FaultSpec> faults);
  const char* name() const noexcept override { return inner_->name(); }
  bool init(const control::JointState& x0) override { return inner_->init(x0); }
  control::TickStatus feedback(double t, const control::JointState& x, control::Command& cmd) noexcept override;
  void prepare() noexcept override { inner_->prepare(); }

  const control::Controller& inner() const noexcept { return *inner_; }
  const InjectionCounters& counters() const noexcept { return counters_; }

 private:
  std::unique_ptr<control::Controller> inner_;
  std::vector<FaultSpec> faults_;
  std::vector<char> fired_;  // per fault: a one-cycle fault fired already
  InjectionCounters counters_;
};

class FaultInjectingTransport final : public Transport {
 public:
  FaultInjectingTransport(std::unique_ptr<Transport> inner, std::vector<FaultSpec> faults, double period_s);
  const char* name() const noexcept override { return inner_->name(); }
  bool start(double timeout_s, Measurement& first, std::string& error) override {
    return inner_->start(timeout_s, first, error);
  }
  RxStatus receive(std::int64_t deadline_ns, Measurement& m) noexcept override;
  bool send(const VectorQ& tau_wire) noexcept override { return inner_->send(tau_wire); }
  bool robot_adds_gravity() const noexcept override { return inner_->robot_adds_gravity(); }
  bool may_command() const noexcept override { return inner_->may_command(); }
  std::uint8_t state_code() const noexcept override { return inner_->state_code(); }
  const char* state_name() const noexcept override { return inner_->state_name(); }
  std::int64_t phase_correction_ns() const noexcept override { return inner_->phase_correction_ns(); }
  TransportCounters counters() const noexcept override { return inner_->counters(); }
  void report(nlohmann::json& report) const override { inner_->report(report); }

  const InjectionCounters& counters_injected() const noexcept { return counters_; }

 private:
  std::unique_ptr<Transport> inner_;
  std::vector<FaultSpec> faults_;
  std::vector<char> fired_;
  double period_s_;
  InjectionCounters counters_;
};

}  // namespace loop
