// TEST HOOK: the fault-injecting decorators of loop/fault_injection.hpp.
#include "loop/fault_injection.hpp"

#include <chrono>
#include <cmath>
#include <limits>

namespace loop {

const char* to_string(InjectedFault f) noexcept {
  switch (f) {
    case InjectedFault::SolverNan: return "nan";
    case InjectedFault::ComputeStall: return "stall";
    case InjectedFault::MeasurementSpike: return "spike";
  }
  return "unknown";
}

bool FaultSpec::active(double t, bool& fired_once) const noexcept {
  if (duration_s > 0.0) return t >= start_s && t < start_s + duration_s;
  if (fired_once || t < start_s) return false;
  fired_once = true;
  return true;
}

namespace {
// A whole number (no trailing text); false otherwise.
bool number(const std::string& s, double& out) {
  try {
    std::size_t used = 0;
    out = std::stod(s, &used);
    return used == s.size() && std::isfinite(out);
  } catch (const std::exception&) {
    return false;
  }
}
}  // namespace

bool parse_fault_spec(const std::string& text, FaultSpec& out, std::string& error) {
  out = FaultSpec{};
  out.text = text;
  const auto at = text.find('@');
  if (at == std::string::npos) return error = "expected KIND@START[+DURATION][:VALUE[:JOINT]]", false;
  const std::string kind = text.substr(0, at);
  if (kind == "nan") out.kind = InjectedFault::SolverNan;
  else if (kind == "stall") out.kind = InjectedFault::ComputeStall;
  else if (kind == "spike") out.kind = InjectedFault::MeasurementSpike;
  else return error = "KIND must be nan, stall or spike, not '" + kind + "'", false;
  std::string rest = text.substr(at + 1), when = rest, value, joint;
  if (const auto c = rest.find(':'); c != std::string::npos) {
    when = rest.substr(0, c);
    value = rest.substr(c + 1);
    if (const auto c2 = value.find(':'); c2 != std::string::npos) {
      joint = value.substr(c2 + 1);
      value = value.substr(0, c2);
    }
  }
  std::string start = when, dur;
  if (const auto p = when.find('+'); p != std::string::npos) {
    start = when.substr(0, p);
    dur = when.substr(p + 1);
  }
  if (!number(start, out.start_s) || out.start_s < 0) return error = "START must be a time >= 0 (s)", false;
  if (!dur.empty() && (!number(dur, out.duration_s) || out.duration_s < 0)) return error = "DURATION must be >= 0 (s)", false;
  out.value = out.kind == InjectedFault::ComputeStall ? 5.0 : 0.3;
  if (!value.empty() && !number(value, out.value)) return error = "VALUE must be a number", false;
  if (out.kind == InjectedFault::ComputeStall && !(out.value > 0 && out.value <= 10'000))
    return error = "a stall VALUE is 0 < ms <= 10000", false;
  if (!joint.empty()) {
    double j = 0;
    if (out.kind != InjectedFault::MeasurementSpike || !number(joint, j) || j < 1 || j > 7 || j != std::floor(j))
      return error = "JOINT (spike only) must be 1..7", false;
    out.joint = static_cast<int>(j) - 1;
  }
  return true;
}

FaultInjectingController::FaultInjectingController(std::unique_ptr<control::Controller> inner,
                                                   std::vector<FaultSpec> faults)
    : inner_(std::move(inner)), faults_(std::move(faults)), fired_(faults_.size(), 0) {}

control::TickStatus FaultInjectingController::feedback(double t, const control::JointState& x,
                                                       control::Command& cmd) noexcept {
  const control::TickStatus st = inner_->feedback(t, x, cmd);
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const FaultSpec& f = faults_[i];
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

FaultInjectingTransport::FaultInjectingTransport(std::unique_ptr<Transport> inner, std::vector<FaultSpec> faults,
                                                 double period_s)
    : inner_(std::move(inner)), faults_(std::move(faults)), fired_(faults_.size(), 0), period_s_(period_s) {}

RxStatus FaultInjectingTransport::receive(std::int64_t deadline_ns, Measurement& m) noexcept {
  const RxStatus s = inner_->receive(deadline_ns, m);
  if (s != RxStatus::Fresh) return s;
  for (std::size_t i = 0; i < faults_.size(); ++i) {
    const FaultSpec& f = faults_[i];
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

}  // namespace loop
