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
json quantisation_section(const Master& t) {
  double worst_q = 0.0, smallest_effort = 1e300;
  json q_err = json::array(), q_step = json::array();
  for (int n = 1; n <= t.drives(); ++n) {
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

json drives_section(const Master& t) {
  json drives = json::array();
  for (int n = 1; n <= t.drives(); ++n) {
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

void report_bus(const Master& master, json& j) {
  const CanCounters& c = master.can_counters();
  const CanTransportConfig& cfg = master.config();
  const double loop_s = static_cast<double>(c.cycles) * cfg.period_s;
  json can = counters_section(c);
  can.update({{"interface", cfg.interface},
              {"bitrate_nominal", kBusRates.nominal_bps},
              {"bitrate_data", kBusRates.data_bps},
              {"bus_load_percent", loop_s > 0 ? 100.0 * c.loop_bus_time_s / loop_s : 0.0},
              {"bus_load_budget_percent", 100.0 * bus_load_budget(cfg.period_s, master.drives(), cfg.heartbeat_ms)},
              {"robot", cfg.robot},
              {"node_count", master.drives()},
              {"bus_load_definition", "the loop's frames (sent and received) at 1/8 Mbit/s with worst-case stuffing, "
                                      "over the loop's cycles times the period"},
              {"heartbeat_ms", cfg.heartbeat_ms},
              {"heartbeat_timeout_ms", cfg.heartbeat_timeout_ms},
              {"watchdog_cycles", cfg.watchdog_cycles},
              {"feedback_timeout_cycles", cfg.feedback_timeout_cycles},
              {"quantisation", quantisation_section(master)},
              {"layout", to_string(cfg.layout)},
              {"sdo_timeouts", c.sdo_timeouts},
              {"startup", master.startup()},
              {"stop", stop_section(master.stop_event(), cfg, master.drives())}});
  j["can"] = can;
  j["drives"] = drives_section(master);
  j["session"] = {{"final_state", master.state_name()}};
}

}  // namespace loop
