// The controller program's report (JSON, --report) and its one-line summary on stderr: the loop's
// section (loop/report.hpp), the controller's (its settings, what it counted, the command latency, the
// task's arrivals), the cycle statistics, the transport's sections and the command guard's.
#pragma once

#include <control/controller.hpp>
#include <control/task_config.hpp>
#include <loop/cycle.hpp>
#include <loop/report.hpp>
#include <loop/transport.hpp>
#include <nlohmann/json.hpp>
#include <rt/cycle_stats.hpp>
#include <rt/latency_histogram.hpp>
#include <safety/command_guard.hpp>
#include <shell/exit_code.hpp>
#include <task/arrivals.hpp>
#include <vector>

namespace iiwa_mpc {

// What the loop produced.
struct LoopResult {
  loop::StopReason stop = loop::StopReason::Completed;
  loop::Verdict verdict;
  std::vector<task::Arrival> arrivals;
  double last_ee_error_mm = -1.0;
  loop::CycleCounters cycle;
  // Measurement in -> command out of every commanding cycle (1 us bins up to 10 ms).
  rt::LatencyHistogram command_latency{10000, 0};
  rt::LatencyHistogram command_ready{10000, 0};  // measurement in -> command handed to send()
};

// The parts of the program the report reads (of an N-joint robot; instantiated for SOLVER_JOINT_COUNTS).
template <int N>
struct ReportInputs {
  const char* program;
  const std::string& transport_name;
  bool tsid;
  const control::generic::TaskConfig<N>& task;
  const control::generic::Controller<N>& controller;
  const loop::generic::Transport<N>& transport;
  const safety::generic::CommandGuard<N>& guard;
};

template <int N>
nlohmann::json make_report(const ReportInputs<N>& in, const LoopResult& out, const rt::CycleStats& stats,
                           const loop::LoopReport& lr);
// The histogram file (cyclictest -h format), the report file, the summary line; the exit code.
template <int N>
shell::ExitCode write_outputs(const ReportInputs<N>& in, const LoopResult& out, const rt::CycleStats& stats,
                              const loop::LoopReport& lr, const nlohmann::json& report, const std::string& report_path,
                              const std::string& histogram_path);

}  // namespace iiwa_mpc
