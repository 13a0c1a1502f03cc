// iiwa-sim: one closed loop in simulation, as fast as possible (no real-time pacing), with a JSON
// summary and an optional per-tick CSV log. The default config is the paper's pick-and-place task.
//
//   iiwa-sim --controller cl|ol|tsid [--config FILE] [--duration S] [--horizon N] [--iterations K]
//            [--iteration-cutoff-us US] [--seed S] [--set key=value ...] [--json FILE] [--csv FILE]
//            [--safety-stop] [--plant ideal|iiwa] [--robot iiwa14|panda|ur5]
// --robot runs another arm of robots/registry.hpp (the task file must be for it: its `robot` key); the
// closed loop is the one of the robot's joint count (closed_loop/closed_loop.hpp), chosen at start-up.
// --plant picks the simulated arm (sim/plant.hpp; --set plant.KEY=VALUE changes one effect); the summary's
// `plant` section names the preset, the seed and every effect's value.
// The simulated robot observes its limits as KUKA's controller would enforce them: the summary's
// `safety` section counts the would-be safety stops (first: time, joint, limit, value); --safety-stop
// makes it stop the arm instead (the run then ends in status safety_stop).
// Without --config it runs the built-in copy of robot/tasks/pick_place.yaml (as every program does).
//
// Exit codes (shell/exit_code.hpp): 0 ok, 1 the run ended in a fallback, a safety stop (--safety-stop), an
// error or `failed` (the plant went unstable: the reason is the summary's `error`), 2 bad command line or config, 4 an output file could not be written.
#include <closed_loop/closed_loop.hpp>
#include <iostream>
#include <loop/sim_transport.hpp>
#include <nlohmann/json.hpp>
#include <robots/registry.hpp>
#include <rt/setup_json.hpp>
#include <shell/options.hpp>
#include <shell/program_task.hpp>
#include <shell/report_file.hpp>
#include <shell/task_options.hpp>

namespace {

template <int N>
nlohmann::json to_json(const closed_loop::generic::RunResult<N>& r, const shell::generic::ProgramTask<N>& pt) {
  const control::generic::TaskConfig<N>& task = pt.task;
  nlohmann::json j;
  j["controller"] = r.controller;
  j["config"] = task.source;
  j["duration_s"] = r.duration_s;
  j["ticks"] = r.ticks;
  j["horizon"] = r.horizon;
  j["node_dt"] = task.mpc.node_dt;
  j["control_period_s"] = task.control_period_s;
  j["task"] = task.task->kind();
  j["cycle_period_s"] = task.task->period();
  j["robot"] = task.robot->name;
  j["velocity_limits"] = task.robot->template arm<N>().limits.v_max;
  j["iterations"] = r.iterations;
  j["running_cost"] = r.running_cost;
  j["arrivals"] = nlohmann::json::array();
  for (const auto& a : r.arrivals)
    j["arrivals"].push_back({{"t", a.t}, {"target", std::string(1, a.target)}, {"ee_error_mm", a.ee_error_mm}});
  j["tracking_error_mean"] = r.tracking_error_mean;
  j["velocity_saturation"] = r.velocity_saturation;
  j["velocity_saturation_definition"] =
      "mean over joints of the time average of |v_i|/v_max_i (share of the velocity limit used)";
  j["velocity_limit_hits"] = r.velocity_limit_hits;
  j["max_velocity_ratio"] = r.max_velocity_ratio;
  j["joint_limit_margin_rad"] = r.joint_limit_margin;
  j["solve_us"] = {{"median", r.solve_us.median}, {"p99", r.solve_us.p99}, {"p999", r.solve_us.p999},
                   {"max", r.solve_us.max}};
  j["latency_us"] = {{"median", r.latency_us.median}, {"p99", r.latency_us.p99}, {"p999", r.latency_us.p999},
                     {"max", r.latency_us.max}};
  j["latency_definition"] =
      "measurement in -> command handed to the transport (guard + controller feedback + guard) per commanding cycle";
  j["budget_cuts"] = r.budget_cuts;
  j["fallback_ticks"] = r.fallback_ticks;
  j["guard"] = {{"trips", r.guard_trips}, {"limited_cycles", r.guard_limited}};
  j["plant"] = shell::plant_report(pt.sim.config, pt.sim.velocity_cutoff_hz);
  j["isa"] = rt::isa_info();
  j["code_pages"] = rt::code_pages_at_start();
  j["safety"] = loop::safety_report(r.safety, r.safety_mode, r.safety_stopped, task.control_period_s, *task.robot);
  j["controller_report"] = r.controller_report;
  j["status"] = closed_loop::to_string(r.outcome);
  if (!r.error.empty()) j["error"] = r.error;
  return j;
}

struct Options {
  shell::TaskOptions task;
  std::string json_path, csv_path;
  double duration = -1;
  long long seed = -1;
  bool quiet = false;
  bool safety_stop = false;
};

// Runs the loop of an N-joint robot and writes its outputs.
template <int N>
shell::ExitCode run(const Options& o) {
  shell::generic::ProgramTask<N> task;
  if (!shell::load_task(o.task.config, o.task.overrides(), "iiwa-sim", task, o.task.robot))
    return shell::ExitCode::BadUsage;
  if (o.seed >= 0) task.sim.config.seed = static_cast<std::uint64_t>(o.seed);
  closed_loop::generic::RunOptions<N> opt;
  opt.controller = o.task.controller;
  opt.duration_s = o.duration > 0 ? o.duration : task.task.duration_s;
  opt.keep_log = !o.csv_path.empty();
  opt.safety_stop = o.safety_stop;
  closed_loop::generic::RunResult<N> r;
  try {
    r = closed_loop::generic::run(task, opt);
  } catch (const std::exception& e) {
    std::cerr << "iiwa-sim: " << e.what() << "\n";
    return shell::ExitCode::BadUsage;
  }
  const nlohmann::json j = to_json(r, task);
  if (shell::write_report("iiwa-sim", o.json_path, j) != shell::ExitCode::Ok) return shell::ExitCode::IoError;
  std::string error;
  if (!o.csv_path.empty() && !shell::write_text_file(o.csv_path, closed_loop::generic::log_csv(r), error)) {
    std::cerr << "iiwa-sim: " << error << "\n";
    return shell::ExitCode::IoError;
  }
  if (!o.quiet) std::cout << j.dump(2) << "\n";
  if (r.outcome == closed_loop::Outcome::Error || r.outcome == closed_loop::Outcome::Failed) std::cerr << "iiwa-sim: " << r.error << "\n";
  return r.outcome == closed_loop::Outcome::Ok ? shell::ExitCode::Ok : shell::ExitCode::Failed;
}

// The robot's joint count picks the loop, once (an unknown robot or one without a model: its error).
shell::ExitCode run_robot(const Options& o) {
  int dof = 0;
  try {
    dof = robots::get(o.task.robot).dof;
  } catch (const std::exception& e) {
    std::cerr << "iiwa-sim: " << e.what() << "\n";
    return shell::ExitCode::BadUsage;
  }
  return dof == 6 ? run<6>(o) : run<7>(o);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Closed-loop simulation of an arm (the iiwa 14, or --robot) under MPC or TSID, as fast as possible"};
  Options o;
  shell::add_task_options(app, o.task, "the task file's mpc.iteration_cutoff_us");
  shell::add_robot_option(app, o.task);
  shell::add_plant_option(app, o.task.sets);
  app.add_option("--duration", o.duration, "simulated seconds (default: the config's duration_s)")
      ->check(CLI::Range(1e-3, 1e6));
  app.add_option("--seed", o.seed, "seed of the simulated sensors' noise (overrides sim.seed)")
      ->check(CLI::Range(0LL, 1LL << 62));
  app.add_option("--json", o.json_path, "write the JSON summary to this file");
  app.add_option("--csv", o.csv_path, "write the per-tick log (CSV) to this file");
  app.add_flag("--quiet", o.quiet, "do not print the summary");
  app.add_flag("--safety-stop", o.safety_stop,
               "the simulated robot enforces its limits as KUKA's controller does (a joint beyond its position or "
               "velocity limit, a torque beyond its limit: the arm brakes and ignores every later command); default: "
               "the would-be stops are only counted (summary section safety)");
  if (const auto rc = shell::parse_command_line(app, argc, argv)) return shell::code(*rc);
  return shell::code(run_robot(o));
}
