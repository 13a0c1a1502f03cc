// One closed loop in simulation, as fast as the machine allows (no real-time pacing): a controller
// (cl / ol MPC or the TSID baseline) drives the simulated iiwa (sim/) for duration_s at the task's
// control period, and every controller is scored the same way:
//   running_cost         sum over ticks of l_run(x^, u) * dt, the OCP's running cost at time t (node 0's
//                        terms at t: task weights of [t, t + delta]) at the measured state x^ and the full
//                        torque u = tau_cmd + g(q) the robot applied before saturation
//   arrivals             at the end of every half cycle (t = (h + 1) Tc / 2): |p_ee - p_target| in mm
//   tracking_error_mean  mean |x^ - x1*| (x1*: the previous solution's prediction for this tick; MPC only)
//   velocity_saturation  mean over joints of the time average of |v_i| / v_max,i (how much of the velocity
//                        limit is used); velocity_limit_hits: fraction of (tick, joint) with |v_i| >= v_max,i
//   solve_us             wall time of each controller tick (median, p99, p99.9, max)
//   joint_limit_margin   the smallest distance of any joint to its position limit over the run (rad)
#pragma once

#include <control/controller.hpp>
#include <control/task_config.hpp>
#include <string>
#include <vector>

namespace closed_loop {

struct RunOptions {
  std::string controller = "cl";  // cl | ol | tsid
  double duration_s = 10.0;
  bool keep_log = true;           // fill RunResult::log (one record per tick)
};

struct TickRecord {
  double t;
  double q[7], v[7];
  double tau_cmd[7];  // sent (gravity excluded)
  double tau[7];      // full torque the controller asked for (tau_cmd + g(q))
  double ee[3], target[3];
  double position_weight;
  double x1_error;    // |x^ - x1*| (0 for tsid)
  double solve_us;
  double running_cost;  // this tick's l_run * dt
  int iterations;
  int forward_passes;
  int backward_passes;
  int fallback;
};

struct Arrival {
  double t;
  char target;  // 'a' or 'b'
  double ee_error_mm;
};

// The arrivals of the pick-and-place task: at the end of half cycle h (t = h Tc/2) the end effector
// should be at target a (h odd: the 1st, 3rd, ... half cycle) or b. update() is called with the time
// of the state q; when that time reaches the next half-cycle end (within half a control period) it
// fills `out` with the end-effector error and returns true. noexcept, no allocation (real-time loops).
class ArrivalTracker {
 public:
  ArrivalTracker(const iiwa_solver::PickPlaceParams& task, double control_dt) noexcept
      : task_(task), half_(0.5 * task.cycle_period), dt_(control_dt) {}
  bool update(double t, const iiwa14::VectorQ& q, Arrival& out) noexcept;

 private:
  iiwa_solver::PickPlaceParams task_;
  double half_, dt_;
  long next_ = 1;  // the next arrival is at next_ * half_
};

struct Percentiles {
  double median = 0, p99 = 0, p999 = 0, max = 0;
};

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
  long fallback_ticks = 0;
  std::string status = "ok";  // ok | fallback | error
  std::string error;          // why, when status is error
  std::vector<TickRecord> log;
};

// The controller named by options.controller, configured from the task (throws ConfigError on an
// unknown name).
std::unique_ptr<control::Controller> make_controller(const control::TaskConfig& task, const std::string& name);

// Runs one closed loop. Never throws for a controller's runtime failure: it is reported in the result.
RunResult run(const control::TaskConfig& task, const RunOptions& options);

Percentiles percentiles(std::vector<double> samples);

}  // namespace closed_loop
