#include "loop/sim_transport.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

namespace loop {

namespace generic {

template <int N>
bool SimTransport<N>::start(double, Measurement& first, std::string& error) {
  if (robot_.reset(x0_.q, x0_.v) != sim::SimStatus::Ok) {
    error = "the simulated arm cannot start from the task's initial state";
    return false;
  }
  velocity_.reset();
  return receive(0, first) == RxStatus::Fresh;
}

template <int N>
RxStatus SimTransport<N>::receive(std::int64_t, Measurement& m) noexcept {
  const sim::generic::Measurement<N>& s = robot_.measurement();
  m.t = s.t;
  m.t_ns = std::llround(s.t * 1e9);
  m.x.q = s.q;
  m.x.v = estimate_ ? velocity_.update(s.t, s.q) : s.v;
  m.tau_measured = s.tau_motor;
  ++counters_.received;
  ++counters_.accepted;
  return RxStatus::Fresh;
}

template <int N>
bool SimTransport<N>::send(const VectorQ& tau_wire) noexcept {
  ++counters_.sent;
  if (robot_.step(tau_wire) == sim::SimStatus::NonFinite) ++sim_faults_;
  const bool accepted = !robot_.safety_stopped();  // a stopped robot (also by this command) ignored it and braked
  counters_.commands += accepted;
  return accepted;
}

template <int N>
void SimTransport<N>::report(nlohmann::json& j) const {
  j["messages"] = {{"sent", 0}, {"received", 0}, {"lost", 0}, {"late", 0}, {"malformed", 0}, {"out_of_order", 0}};
  j["sim_faults"] = sim_faults_;
  j["robot_safety"] = safety_report(robot_.safety(), robot_.config().control_dt, robot_.robot());
}

#define LOOP_SIM_TRANSPORT(n) template class SimTransport<n>;
SOLVER_JOINT_COUNTS(LOOP_SIM_TRANSPORT)
#undef LOOP_SIM_TRANSPORT

}  // namespace generic

namespace {
nlohmann::json event_json(const sim::SafetyEvent& e, const robots::Robot& robot) {
  if (e.kind == sim::LimitKind::None) return nullptr;
  const bool finite = std::isfinite(e.value);
  return {{"tick", e.tick},
          {"t", e.t},
          {"joint", robot.joint_names[static_cast<std::size_t>(e.joint)]},
          {"limit_kind", sim::to_string(e.kind)},
          {"value", finite ? nlohmann::json(e.value) : nlohmann::json("non-finite")},
          {"limit", e.limit},
          {"ratio", finite && e.limit != 0.0 ? nlohmann::json(e.value / e.limit) : nlohmann::json(nullptr)}};
}
}  // namespace

template <int N>
nlohmann::json safety_report(const sim::generic::SafetyMonitor<N>& s, double control_dt, const robots::Robot& robot) {
  return safety_report(s.counters(), s.config().mode, s.stopped(), control_dt, robot);
}
#define LOOP_SAFETY_REPORT(n) \
  template nlohmann::json safety_report<n>(const sim::generic::SafetyMonitor<n>&, double, const robots::Robot&);
SOLVER_JOINT_COUNTS(LOOP_SAFETY_REPORT)
#undef LOOP_SAFETY_REPORT

nlohmann::json safety_report(const sim::SafetyCounters& c, sim::SafetyMode mode, bool stopped, double control_dt,
                             const robots::Robot& robot) {
  nlohmann::json by = nlohmann::json::object();
  for (int k = 1; k < sim::kNumLimitKinds; ++k)
    by[sim::to_string(static_cast<sim::LimitKind>(k))] = c.by_kind[static_cast<std::size_t>(k)];
  return {{"mode", sim::to_string(mode)},
          {"stopped", stopped},
          {"stops", c.stops},
          {"violations", c.episodes},
          {"violations_by_limit", by},
          {"violation_ticks", c.violation_ticks},
          {"stop", event_json(c.stop, robot)},
          {"first_violation", event_json(c.first, robot)},
          {"last_violation", event_json(c.last, robot)},
          {"brakes_closed_t", c.brakes_tick >= 0 ? nlohmann::json(static_cast<double>(c.brakes_tick) * control_dt)
                                                 : nlohmann::json(nullptr)},
          {"definition", "a violation: a joint beyond its URDF position limit, faster than its URDF velocity limit, or "
                         "commanded a torque (gravity excluded) beyond its URDF effort limit or not finite; one per "
                         "(joint, limit) entering violation. enforce: the first stops the arm (braking, then the "
                         "brakes hold; commands refused); observe: counted only (would-be stops)"}};
}

}  // namespace loop
