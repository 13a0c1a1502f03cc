// One closed loop in simulation, as fast as the machine allows (no real-time pacing): the product's
// own control cycle (loop/cycle.hpp: measurement -> guard -> controller -> guard -> command) with a
// controller (cl / ol MPC or the TSID baseline) drives the simulated iiwa (sim/, through
// loop::SimTransport) for duration_s at the task's control period, and every controller is scored the
// same way:
//   running_cost         sum over ticks of l_run(x^, u) * dt, the OCP's running cost at time t (node 0's
//                        terms at t: task weights of [t, t + delta]) at the measured state x^ and the full
//                        torque u = tau_cmd + g(q) the robot applied before saturation
//   arrivals             at the end of every half cycle (t = (h + 1) Tc / 2): |p_ee - p_target| in mm
//   tracking_error_mean  mean |x^ - x1*| (x1*: the previous solution's prediction for this tick; MPC only)
//   velocity_saturation  mean over joints of the time average of |v_i| / v_max,i (how much of the velocity
//                        limit is used); velocity_limit_hits: fraction of (tick, joint) with |v_i| >= v_max,i
//   solve_us             wall time of each cycle's compute (guard + controller feedback + preparation;
//                        median, p99, p99.9, max; rt's percentiles)
//   latency_us           measurement in -> command handed to the transport, each commanding cycle (guard +
//                        controller feedback + guard; the preparation runs after the send, and the simulated
//                        arm's step, which SimTransport::send performs, is not counted)
//   budget_cuts          cycles whose controller work the compute budget cut (the best available policy used)
//   guard_trips          cycles the command guard found a reason to hold (a fallback, a bad state)
//   joint_limit_margin   the smallest distance of any joint to its position limit over the run (rad)
//   safety               the simulated robot's safety controller (sim/safety_monitor.hpp): the would-be
//                        safety stops of KUKA's controller (a joint beyond its position or velocity limit,
//                        a commanded torque beyond its limit), counted with the first one's time, joint and
//                        value; by default observed only (the run goes on), RunOptions::safety_stop
//                        enforces them (the arm brakes and ignores every later command)
// Generic over the arm's joint count N (namespace generic; the names without N are the 7-joint ones): a
// program picks N once, from its robot's dof, before the run.
#pragma once

#include <control/controller.hpp>
#include <loop/cycle.hpp>
#include <nlohmann/json.hpp>
#include <sim/safety_monitor.hpp>
#include <string>
#include <task/arrivals.hpp>
#include <vector>

#include <shell/program_task.hpp>

namespace closed_loop {

namespace generic {

template <int N>
struct RunOptions {
  std::string controller = "cl";  // cl | ol | tsid
  control::generic::Controller<N>* controller_instance = nullptr;  // if set: run this one (named `controller` in results)
  double duration_s = 10.0;
  bool keep_log = true;           // fill RunResult::log (one record per tick)
  bool safety_stop = false;       // the robot enforces its limits (stops the arm) instead of observing them
};

// One tick: the control cycle as the loop logs it (the measurement, the command sent, the timing) and
// the simulation's scores at the same measurement.
template <int N>
struct TickRecord {
  loop::generic::CycleRecord<N> cycle;
  double tau_applied[N];  // the whole torque the robot applied before saturation (tau_cmd + g(q))
  double ee[3], target[3];          // at the measured configuration; the task's target at t
  double position_weight;
  double x1_error;      // |x^ - x1*| (0 for tsid)
  double running_cost;  // this tick's l_run * dt
  int iterations;
  int forward_passes;
  int backward_passes;
};

}  // namespace generic

using task::Arrival;

// How a simulated run ended: "ok", "fallback" (the guard held in some cycles), "safety_stop"
// (RunOptions::safety_stop and the robot stopped the arm), "error".
enum class Outcome { Ok, Fallback, SafetyStop, Error, Failed };  // Failed: the plant went unstable
const char* to_string(Outcome s) noexcept;

struct Percentiles {
  double median = 0, p99 = 0, p999 = 0, max = 0;
};

namespace generic {

template <int N>
struct RunResult {
  std::string controller;
  double duration_s = 0;
  long ticks = 0;
  int horizon = 0;
  int iterations = 0;
  double running_cost = 0;
  std::vector<Arrival> arrivals;
  double tracking_error_mean = 0;
  double velocity_saturation = 0;
  double velocity_limit_hits = 0;
  double max_velocity_ratio = 0;
  double joint_limit_margin = 0;
  Percentiles solve_us;
  Percentiles latency_us;
  long budget_cuts = 0;
  long fallback_ticks = 0;     // the controller returned Fallback
  long guard_trips = 0;        // the guard found a reason to hold (fallbacks included)
  long guard_limited = 0;      // cycles the guard's box or rate limit changed the torque
  sim::SafetyMode safety_mode = sim::SafetyMode::Observe;
  sim::SafetyCounters safety;  // the robot's limit violations (would-be stops when observed)
  bool safety_stopped = false;  // enforced and stopped
  Outcome outcome = Outcome::Ok;
  std::string error;          // why, when status is error
  nlohmann::json controller_report;  // what the controller counted (Controller::report)
  std::vector<TickRecord<N>> log;
};

// Runs one closed loop (throws task::ConfigError for an unknown controller name). Never throws for a
// controller's runtime failure: it is reported in the result.
template <int N>
RunResult<N> run(const shell::generic::ProgramTask<N>& task, const RunOptions<N>& options);

// The per-tick log as CSV: the control cycle's columns (loop/cycle_log.hpp), then tau_applied1..N,
// ee_x, ee_y, ee_z, target_x, target_y, target_z, position_weight, x1_error, running_cost, iterations,
// forward_passes, backward_passes.
template <int N>
std::string log_csv(const RunResult<N>& r);

}  // namespace generic

// The 7-joint names.
using RunOptions = generic::RunOptions<7>;
using TickRecord = generic::TickRecord<7>;
using RunResult = generic::RunResult<7>;
using generic::log_csv;
using generic::run;

}  // namespace closed_loop
