// The bus master's report sections: "can" (counters, bus load, quantisation, the stop), "drives", "session".
#include <algorithm>
#include <can/bus_budget.hpp>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "loop/can_transport.hpp"

namespace loop {

using namespace can;
using nlohmann::json;

namespace {
std::string hex4(std::uint32_t v) {
  char b[12];
  std::snprintf(b, sizeof b, "0x%04X", v);
  return b;
}

json stop_section(const CanStopEvent& e, const CanTransportConfig& cfg, int drives) {
  if (e.reason == CanStop::None) return nullptr;
  json stop = {{"reason", to_string(e.reason)}, {"cycle", e.cycle}, {"t", e.t}, {"detail", e.detail}};
  if (valid_node(e.node, drives)) {
    stop["joint"] = cfg.joint_names[static_cast<std::size_t>(e.node - 1)];
    stop["node"] = e.node;
    stop["since_last_frame_ms"] = e.since_last_frame_ms;
    stop["since_last_frame_cycles"] = e.since_last_frame_ms * 1e-3 / cfg.period_s;
  } else {
    stop["joint"] = nullptr;
    stop["node"] = nullptr;
  }
  if (e.reason == CanStop::Emcy) stop["emcy_code"] = hex4(e.detail);
  if (e.reason == CanStop::DriveFault || e.reason == CanStop::EnableRefused)
    stop["state"] = to_string(static_cast<State402>(e.detail));
  return stop;
}

// The torque command's fixed-point quantisation per drive: the largest error seen and the step.
json quantisation_section(const CanTransport& t) {
  double worst_q = 0.0, smallest_effort = 1e300;
  json q_err = json::array(), q_step = json::array();
  for (int n = 1; n <= t.master().drives(); ++n) {
    const DriveView& d = t.drive(n);
    worst_q = std::max(worst_q, d.max_quantisation_nm);
    smallest_effort = std::min(smallest_effort, t.config().rated_torque_nm[static_cast<std::size_t>(n - 1)]);
    q_err.push_back(d.max_quantisation_nm);
    q_step.push_back(d.lsb);
  }
  return {{"max_error_nm", q_err}, {"step_nm", q_step}, {"worst_nm", worst_q},
          {"worst_percent_of_smallest_effort", 100.0 * worst_q / smallest_effort}};
}

json counters_section(const CanCounters& c) {
  return {{"frames_sent", c.frames_sent},     {"frames_received", c.frames_received},
          {"sync_sent", c.sync_sent},         {"commands_sent", c.commands_sent},
          {"feedback_received", c.feedback_received}, {"lost", c.lost},
          {"late", c.late},                   {"malformed", c.malformed},
          {"unknown_id", c.unknown_id},       {"unknown_node", c.unknown_node},
          {"foreign", c.foreign},             {"error_frames", c.error_frames},
          {"bus_off", c.bus_off},             {"error_passive", c.error_passive},
          {"emcy_received", c.emcy_received}, {"heartbeats_received", c.heartbeats_received},
          {"send_errors", c.send_errors},     {"cycles", c.cycles},
          {"cycles_without_feedback", c.cycles_without_feedback}, {"extrapolated_cycles", c.extrapolated}};
}

json drives_section(const CanTransport& t) {
  json drives = json::array();
  for (int n = 1; n <= t.master().drives(); ++n) {
    const DriveView& d = t.drive(n);
    drives.push_back({{"joint", t.config().joint_names[static_cast<std::size_t>(n - 1)]},
                      {"node", n},
                      {"state", to_string(d.state)},
                      {"nmt", to_string(d.nmt)},
                      {"emcy", d.emcy},
                      {"last_emcy", d.last_emcy_code == 0 && d.emcy == 0
                                        ? json(nullptr)
                                        : json{{"code", hex4(d.last_emcy_code)}, {"register", d.last_emcy_register},
                                               {"t", d.last_emcy_t}}},
                      {"faults", d.faults},
                      {"lost", d.lost},
                      {"late", d.late}});
  }
  return drives;
}

}  // namespace

void CanTransport::report(json& j) const {
  const CanCounters& c_ = master_.can_counters();
  const CanTransportConfig& cfg_ = master_.config();
  const double loop_s = static_cast<double>(c_.cycles) * cfg_.period_s;
  json can = counters_section(c_);
  can.update({{"interface", cfg_.interface},
              {"bitrate_nominal", kBusRates.nominal_bps},
              {"bitrate_data", kBusRates.data_bps},
              {"bus_load_percent", loop_s > 0 ? 100.0 * c_.loop_bus_time_s / loop_s : 0.0},
              {"bus_load_budget_percent", 100.0 * cycle_bus_load(cfg_.period_s, master_.drives())},
              {"robot", cfg_.robot},
              {"node_count", master_.drives()},
              {"bus_load_definition", "the loop's frames (sent and received) at 1/8 Mbit/s with worst-case stuffing, "
                                      "over the loop's cycles times the period"},
              {"heartbeat_ms", cfg_.heartbeat_ms},
              {"heartbeat_timeout_ms", cfg_.heartbeat_timeout_ms},
              {"watchdog_cycles", cfg_.watchdog_cycles},
              {"feedback_timeout_cycles", cfg_.feedback_timeout_cycles},
              {"quantisation", quantisation_section(*this)},
              {"layout", to_string(cfg_.layout)},
              {"sdo_timeouts", c_.sdo_timeouts},
              {"startup", master_.startup()},
              {"stop", stop_section(master_.stop_event(), cfg_, master_.drives())}});
  j["can"] = can;
  j["drives"] = drives_section(*this);
  j["session"] = {{"final_state", state_name()}};
}

}  // namespace loop
