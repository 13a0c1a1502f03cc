#include "fault_hooks.hpp"

#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <shell/fault_spec.hpp>

namespace bringup {

namespace {
constexpr const char* kKindNames[] = {"nan", "stall", "spike"};
}  // namespace

const char* to_string(InjectedFault f) noexcept {
  const auto i = static_cast<std::size_t>(f);
  return i < std::size(kKindNames) ? kKindNames[i] : "unknown";
}

bool HookFault::active(double t, bool& fired_once) const noexcept {
  if (duration_s > 0.0) return t >= start_s && t < start_s + duration_s;
  if (fired_once || t < start_s) return false;
  fired_once = true;
  return true;
}

bool parse_hook_fault(const std::string& text, int joints, HookFault& out, std::string& error) {
  shell::FaultSpec s;
  int kind = 0;
  if (!shell::FaultSpec::parse(text, kKindNames, s, kind, error)) return false;
  out = HookFault{};
  out.text = text;
  out.kind = static_cast<InjectedFault>(kind);
  if (!s.required_number("start", 0.0, 1e7, out.start_s, error) || !s.number("dur", 0.0, 1e7, 0.0, out.duration_s, error))
    return false;
  if (out.kind == InjectedFault::ComputeStall) {
    if (!s.number("ms", 1e-3, 10'000.0, 5.0, out.value, error)) return false;
  } else if (out.kind == InjectedFault::MeasurementSpike) {
    long long joint = 4;
    if (!s.number("rad", -10.0, 10.0, 0.3, out.value, error) || !s.integer("joint", 1, joints, 4, joint, error)) return false;
    out.joint = static_cast<int>(joint) - 1;
  }
  return s.finish(error);
}

namespace generic {

template <int N>
FaultInjectingController<N>::FaultInjectingController(std::unique_ptr<Controller> inner, std::vector<HookFault> faults)
    : inner_(std::move(inner)), faults_(std::move(faults)), fired_(faults_.size(), 0) {}

template <int N>
control::TickStatus FaultInjectingController<N>::feedback(double t, const JointState& x, Command& cmd) noexcept {
  const control::TickStatus st = inner_->feedback(t, x, cmd);
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const HookFault& f = faults_[i];
    if (f.kind == InjectedFault::MeasurementSpike) continue;
    bool fired = fired_[i] != 0;
    if (!f.active(t, fired)) continue;
    fired_[i] = fired;
    if (f.kind == InjectedFault::SolverNan) {
      cmd.tau.setConstant(std::numeric_limits<double>::quiet_NaN());
      ++counters_.nan_ticks;
    } else {
      const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double, std::milli>(f.value);
      while (std::chrono::steady_clock::now() < until) {
      }
      ++counters_.stall_ticks;
    }
  }
  return st;
}

template <int N>
void FaultInjectingController<N>::report(nlohmann::json& j) const {
  inner_->report(j);
  nlohmann::json specs = nlohmann::json::array();
  for (const HookFault& f : faults_) specs.push_back(f.text);
  j["test_hook"]["inject_fault"] = specs;
  j["test_hook"]["nan_ticks"] = counters_.nan_ticks;
  j["test_hook"]["stall_ticks"] = counters_.stall_ticks;
  j["test_hook"]["note"] = "faults injected on purpose (--inject-fault): a test run, not a controller result";
}

template <int N>
FaultInjectingTransport<N>::FaultInjectingTransport(std::unique_ptr<Transport> inner, std::vector<HookFault> faults,
                                                    double period_s)
    : loop::generic::ForwardingTransport<N>(std::move(inner)), faults_(std::move(faults)), fired_(faults_.size(), 0), period_s_(period_s) {}

template <int N>
loop::RxStatus FaultInjectingTransport<N>::receive(std::int64_t deadline_ns, Measurement& m) noexcept {
  const loop::RxStatus s = loop::generic::ForwardingTransport<N>::receive(deadline_ns, m);
  if (s != loop::RxStatus::Fresh) return s;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const HookFault& f = faults_[i];
    if (f.kind != InjectedFault::MeasurementSpike) continue;
    bool fired = fired_[i] != 0;
    if (!f.active(m.t, fired)) continue;
    fired_[i] = fired;
    m.x.q(f.joint) += f.value;
    m.x.v(f.joint) += f.value / period_s_;
    ++counters_.spikes;
  }
  return s;
}

template <int N>
void FaultInjectingTransport<N>::report(nlohmann::json& j) const {
  loop::generic::ForwardingTransport<N>::report(j);
  j["test_hook"]["spikes"] = counters_.spikes;
}

#define BRINGUP_FAULT_HOOKS(N)                  \
  template class FaultInjectingController<N>; \
  template class FaultInjectingTransport<N>;
SOLVER_JOINT_COUNTS(BRINGUP_FAULT_HOOKS)
#undef BRINGUP_FAULT_HOOKS

}  // namespace generic

}  // namespace bringup
