#include "loop/sim_transport.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace loop {

bool SimTransport::start(double, Measurement& first, std::string& error) {
  if (robot_.reset(x0_.q, x0_.v) != sim::SimStatus::Ok) {
    error = "the simulated arm cannot start from the task's initial state";
    return false;
  }
  velocity_.reset();
  return receive(0, first) == RxStatus::Fresh;
}

RxStatus SimTransport::receive(std::int64_t, Measurement& m) noexcept {
  const sim::Measurement& s = robot_.measurement();
  m.t = s.t;
  m.t_ns = std::llround(s.t * 1e9);
  m.x.q = s.q;
  m.x.v = estimate_ ? velocity_.update(s.t, s.q) : s.v;
  m.tau_measured = s.tau_motor;
  ++counters_.received;
  ++counters_.accepted;
  return RxStatus::Fresh;
}

bool SimTransport::send(const VectorQ& tau_wire) noexcept {
  ++counters_.sent;
  ++counters_.commands;
  if (robot_.step(tau_wire) == sim::SimStatus::NonFinite) ++sim_faults_;
  return true;
}

void SimTransport::report(nlohmann::json& j) const {
  j["messages"] = {{"sent", 0}, {"received", 0}, {"lost", 0}, {"late", 0}, {"malformed", 0}, {"out_of_order", 0}};
  j["sim_faults"] = sim_faults_;
}

}  // namespace loop
