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
}  // namespace

void CanTransport::report(json& j) const {
  const double loop_s = static_cast<double>(c_.cycles) * cfg_.period_s;
  double worst_q = 0.0, smallest_effort = 1e300;
  json q_err = json::array(), q_step = json::array();
  for (int n = 1; n <= kNumDrives; ++n) {
    const DriveView& d = drive(n);
    worst_q = std::max(worst_q, d.max_quantisation_nm);
    smallest_effort = std::min(smallest_effort, cfg_.rated_torque_nm[static_cast<std::size_t>(n - 1)]);
    q_err.push_back(d.max_quantisation_nm);
    q_step.push_back(d.lsb);
  }
  json stop = nullptr;
  if (stop_.reason != CanStop::None) {
    stop = {{"reason", to_string(stop_.reason)}, {"cycle", stop_.cycle}, {"t", stop_.t}, {"detail", stop_.detail}};
    if (valid_node(stop_.node)) {
      stop["joint"] = cfg_.joint_names[static_cast<std::size_t>(stop_.node - 1)];
      stop["node"] = stop_.node;
      stop["since_last_frame_ms"] = stop_.since_last_frame_ms;
      stop["since_last_frame_cycles"] = stop_.since_last_frame_ms * 1e-3 / cfg_.period_s;
    } else {
      stop["joint"] = nullptr;
      stop["node"] = nullptr;
    }
    if (stop_.reason == CanStop::Emcy) stop["emcy_code"] = hex4(stop_.detail);
    if (stop_.reason == CanStop::DriveFault || stop_.reason == CanStop::EnableRefused)
      stop["state"] = to_string(static_cast<State402>(stop_.detail));
  }
  j["can"] = {
      {"interface", cfg_.interface},
      {"bitrate_nominal", kBusRates.nominal_bps},
      {"bitrate_data", kBusRates.data_bps},
      {"frames_sent", c_.frames_sent},
      {"frames_received", c_.frames_received},
      {"sync_sent", c_.sync_sent},
      {"commands_sent", c_.commands_sent},
      {"feedback_received", c_.feedback_received},
      {"lost", c_.lost},
      {"late", c_.late},
      {"malformed", c_.malformed},
      {"unknown_id", c_.unknown_id},
      {"unknown_node", c_.unknown_node},
      {"foreign", c_.foreign},
      {"error_frames", c_.error_frames},
      {"bus_off", c_.bus_off},
      {"error_passive", c_.error_passive},
      {"emcy_received", c_.emcy_received},
      {"heartbeats_received", c_.heartbeats_received},
      {"send_errors", c_.send_errors},
      {"cycles", c_.cycles},
      {"cycles_without_feedback", c_.cycles_without_feedback},
      {"extrapolated_cycles", c_.extrapolated},
      {"bus_load_percent", loop_s > 0 ? 100.0 * c_.loop_bus_time_s / loop_s : 0.0},
      {"bus_load_budget_percent", 100.0 * cycle_bus_load(cfg_.period_s)},
      {"bus_load_definition", "the loop's frames (sent and received) at 1/8 Mbit/s with worst-case stuffing, "
                              "over the loop's cycles times the period"},
      {"heartbeat_ms", cfg_.heartbeat_ms},
      {"heartbeat_timeout_ms", cfg_.heartbeat_timeout_ms},
      {"watchdog_cycles", cfg_.watchdog_cycles},
      {"feedback_timeout_cycles", cfg_.feedback_timeout_cycles},
      {"quantisation", {{"max_error_nm", q_err}, {"step_nm", q_step}, {"worst_nm", worst_q},
                        {"worst_percent_of_smallest_effort", 100.0 * worst_q / smallest_effort}}},
      {"startup", startup_},
      {"stop", stop}};
  json drives = json::array();
  for (int n = 1; n <= kNumDrives; ++n) {
    const DriveView& d = drive(n);
    drives.push_back({{"joint", cfg_.joint_names[static_cast<std::size_t>(n - 1)]},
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
  j["drives"] = drives;
  j["session"] = {{"final_state", state_name()}};
}

}  // namespace loop
