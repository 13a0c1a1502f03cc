#include "report.hpp"

#include <cmath>
#include <iostream>
#include <rt/cyclictest_format.hpp>
#include <rt/report_json.hpp>
#include <shell/report_file.hpp>

namespace iiwa_mpc {

namespace {

using nlohmann::json;

template <int N>
json controller_section(const ReportInputs<N>& in, const LoopResult& out) {
  const control::generic::TaskConfig<N>& task = in.task;
  json j;
  j["transport"] = in.transport_name;
  j["controller"] = in.controller.name();
  j["config"] = task.source;
  j["task"] = task.task->kind();
  j["horizon"] = in.tsid ? 0 : task.mpc.horizon;
  j["iterations"] = in.tsid ? 0 : task.mpc.max_iterations;
  j["iteration_cutoff_us"] = task.mpc.iteration_cutoff_s * 1e6;
  j["fresh_cycles"] = out.cycle.fresh;
  j["commanded_cycles"] = out.cycle.commanded;
  j["fallback_ticks"] = out.cycle.fallback_ticks;
  j["budget_cuts"] = out.cycle.budget_cuts;
  j["task_clock_held_cycles"] = out.cycle.task_clock_held;
  j["command_latency_us"] = rt::summarize_histogram(out.command_latency);
  j["command_latency_definition"] =
      "measurement received -> command sent (guard + controller feedback + guard + send) per commanding cycle; "
      "the controller's preparation runs after the send";
  j["command_ready_us"] = rt::summarize_histogram(out.command_ready);
  j["command_ready_definition"] = "measurement received -> command handed to send() (guard + feedback + guard)";
  in.controller.report(j);
  j["arrivals"] = json::array();
  for (const auto& a : out.arrivals)
    j["arrivals"].push_back({{"t", a.t}, {"target", std::string(1, a.target)}, {"ee_error_mm", a.ee_error_mm}});
  j["ee_error_mm"] = out.last_ee_error_mm >= 0 ? json(out.last_ee_error_mm) : json(nullptr);
  j["ee_error_definition"] = "end-effector distance to its target at the task's last checkpoint (arrival) of the run";
  return j;
}

json guard_event(const safety::GuardEvent& e, const robots::Robot& robot) {
  if (e.reason == safety::GuardReason::None) return nullptr;
  return {{"cycle", e.cycle},
          {"joint", e.joint < 0 ? json(nullptr) : json(robot.joint_names[static_cast<std::size_t>(e.joint)])},
          {"reason", safety::to_string(e.reason)},
          {"value", std::isfinite(e.value) ? json(e.value) : json("non-finite")}};
}

template <int N>
json guard_section(const safety::generic::CommandGuard<N>& g, const robots::Robot& robot) {
  const safety::generic::GuardCounters<N>& c = g.counters();
  json by_reason = json::object();
  for (int r = 1; r < safety::kNumGuardReasons; ++r)
    by_reason[safety::to_string(static_cast<safety::GuardReason>(r))] = c.trips_by_reason[static_cast<std::size_t>(r)];
  const auto& limit = g.torque_limit();
  return {{"trips", c.trips},           {"trips_by_reason", by_reason},     {"hold_cycles", c.hold_cycles},
          {"clamped_cycles", c.clamped_cycles}, {"rate_limited_cycles", c.rate_limited_cycles},
          {"clamped_by_joint", c.clamped}, {"rate_limited_by_joint", c.rate_limited},
          {"first_trip", guard_event(c.first_trip, robot)}, {"last_trip", guard_event(c.last_trip, robot)},
          {"torque_limit", std::vector<double>(limit.data(), limit.data() + limit.size())},
          {"torque_rate_limit_per_cycle", g.config().torque_rate_limit * g.config().period_s}};
}

template <int N>
void print_summary(const ReportInputs<N>& in, const LoopResult& out, const rt::CycleStats& stats, const loop::LoopReport& lr,
                   const json& report) {
  const auto& cs = report["compute_us"];
  std::cerr << in.program << ": " << loop::to_string(out.verdict.status) << " (" << loop::to_string(out.stop)
            << "): " << stats.cycles() << " cycles, " << stats.missed_periods()
            << " deadline misses, compute p50/p99/p99.9/max " << cs["p50"].get<double>() << "/"
            << cs["p99"].get<double>() << "/" << cs["p999"].get<double>() << "/" << cs["max"].get<double>()
            << " us, page faults " << lr.monitor->usage().minor_faults << "+" << lr.monitor->usage().major_faults
            << ", allocations " << lr.monitor->allocations() << ", guard trips " << in.guard.counters().trips
            << ", command latency p50/p99/max " << out.command_latency.percentile_us(0.5) << "/"
            << out.command_latency.percentile_us(0.99) << "/" << out.command_latency.percentile_us(1.0)
            << " us, budget cuts " << out.cycle.budget_cuts << "\n";
  for (const std::string& why : out.verdict.reasons) std::cerr << in.program << ":   " << why << "\n";
}

}  // namespace

template <int N>
json make_report(const ReportInputs<N>& in, const LoopResult& out, const rt::CycleStats& stats, const loop::LoopReport& lr) {
  json j;
  to_json(j, lr);
  j.update(controller_section(in, out));
  rt::add_cycle_stats(j, stats);
  in.transport.report(j);
  if (j.contains("session")) j["session"]["commanding_interrupted"] = out.cycle.commanding_interrupted;
  j["robot"] = in.task.robot->name;
  j["guard"] = guard_section(in.guard, *in.task.robot);
  return j;
}

template <int N>
shell::ExitCode write_outputs(const ReportInputs<N>& in, const LoopResult& out, const rt::CycleStats& stats,
                              const loop::LoopReport& lr, const json& report, const std::string& report_path,
                              const std::string& histogram_path) {
  std::string error;
  if (!histogram_path.empty() &&
      !rt::write_cyclictest_file(histogram_path, rt::to_cyclictest(stats.histogram(rt::Metric::Wakeup)), error)) {
    std::cerr << in.program << ": " << error << "\n";
    return shell::ExitCode::IoError;
  }
  if (shell::write_report(in.program, report_path, report) != shell::ExitCode::Ok) return shell::ExitCode::IoError;
  print_summary(in, out, stats, lr, report);
  return shell::exit_code(out.verdict.status);
}

#define IIWA_MPC_REPORT(N)                                                                                         \
  template json make_report<N>(const ReportInputs<N>&, const LoopResult&, const rt::CycleStats&,                  \
                               const loop::LoopReport&);                                                         \
  template shell::ExitCode write_outputs<N>(const ReportInputs<N>&, const LoopResult&, const rt::CycleStats&,     \
                                            const loop::LoopReport&, const json&, const std::string&, const std::string&);
SOLVER_JOINT_COUNTS(IIWA_MPC_REPORT)
#undef IIWA_MPC_REPORT

}  // namespace iiwa_mpc
