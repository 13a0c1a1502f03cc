// iiwa-ocp: solves every problem of a reference-format file (shared/reference/reach_public.json,
// box_public.json) with FDDP (box-FDDP when the problem has torque limits) from the stated initial guess,
// and prints one JSON object per problem and line. Exit status: 0 solved (converged or not), 2 bad
// command line or file.
//
// --repeat K times K cold solves of each problem (init + solve from the initial guess; init is not timed)
// and reports the median and minimum wall time (solve_us, solve_us_min) and thread CPU time
// (solve_cpu_us, solve_cpu_us_min), the median time per phase (phases_us: derivatives, backward, forward;
// wall clock inside solve()) and the work (passes, dynamics linearisations). When the file gives
// Crocoddyl's time (expected.solve_us_median) the line carries it and the ratios to our medians
// (speedup: wall, speedup_cpu: CPU time). On a shared machine the CPU time is the steadier figure; the
// solution fields are those of the last solve (every solve is the same computation).
#include <shell/options.hpp>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "solver/fddp.hpp"
#include "solver/iiwa_robot.hpp"
#include "solver/problem_json.hpp"

namespace {

using namespace solver;
using nlohmann::json;

template <typename V>
json to_json(const V& v) {
  json a = json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

double thread_cpu_us() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) * 1e6 + static_cast<double>(t.tv_nsec) * 1e-3;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double minimum(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }

struct Timings {
  std::vector<double> wall, cpu, derivatives, backward, forward;
};

// K cold solves of one problem; the solver holds the last one's result.
Status solve_repeatedly(FddpSolver& solver, const ProblemSpec& spec, int repeat, Timings& t) {
  const OcpProblem& pr = *spec.problem;
  const RobotModel& robot = iiwa14_robot();
  // Initial guess 'quasi_static': xs = x0, us = g(q0), passed as infeasible.
  const std::vector<VectorX> xs(static_cast<std::size_t>(pr.N + 1), pr.x0);
  VectorU g;
  robot.gravity(pr.x0.head<kNq>(), g);
  const std::vector<VectorU> us(static_cast<std::size_t>(pr.N), g);
  SolverOptions options = spec.options;
  options.measure_phases = true;
  Status status = Status::NotInitialised;
  for (int r = 0; r < repeat; ++r) {
    if (solver.init(pr, options) != Status::Ok) return Status::InvalidInput;
    const double c0 = thread_cpu_us();
    const auto t0 = std::chrono::steady_clock::now();
    status = solver.solve(xs, us, false);
    const auto t1 = std::chrono::steady_clock::now();
    t.cpu.push_back(thread_cpu_us() - c0);
    t.wall.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    const SolveInfo& info = solver.info();
    t.derivatives.push_back(info.derivatives_us);
    t.backward.push_back(info.backward_us);
    t.forward.push_back(info.forward_us);
  }
  return status;
}

json report(const ProblemSpec& spec, const FddpSolver& solver, Status status, int repeat, const Timings& t) {
  const SolveInfo& info = solver.info();
  const VectorX& xN = solver.xs().back();
  Vector3 ee;
  iiwa14_robot().ee_position(xN.head<kNq>(), ee);
  json out;
  out["name"] = spec.name;
  out["converged"] = status == Status::Converged;
  out["status"] = to_string(status);
  out["iterations"] = info.iterations;
  out["cost"] = info.cost;
  out["stop"] = info.stop;
  out["ee_final"] = to_json(ee);
  out["us_0"] = to_json(solver.us().front());
  out["xs_N"] = to_json(xN);
  out["repeat"] = repeat;
  out["solve_us"] = median(t.wall);
  out["solve_us_min"] = minimum(t.wall);
  out["solve_cpu_us"] = median(t.cpu);
  out["solve_cpu_us_min"] = minimum(t.cpu);
  out["phases_us"] = {{"derivatives", median(t.derivatives)}, {"backward", median(t.backward)},
                      {"forward", median(t.forward)}};
  out["backward_passes"] = info.backward_passes;
  out["forward_passes"] = info.forward_passes;
  out["derivative_passes"] = info.derivative_passes;
  out["linearised_nodes"] = info.linearised_nodes;
  if (spec.reference_solve_us > 0.0) {
    out["crocoddyl_solve_us"] = spec.reference_solve_us;
    out["speedup"] = spec.reference_solve_us / median(t.wall);
    out["speedup_cpu"] = spec.reference_solve_us / median(t.cpu);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Solve the optimal control problems of a reference-format JSON file with FDDP"};
  std::string path;
  int repeat = 1;
  app.add_option("--problem", path, "problem file (format of shared/reference/reach_public.json)")->required();
  app.add_option("--repeat", repeat, "cold solves per problem; the times reported are medians and minima")
      ->check(CLI::Range(1, 100000));
  if (const auto rc = shell::parse_command_line(app, argc, argv)) return shell::code(*rc);

  const ProblemFile file = read_problem_file(path);
  if (!file.ok()) {
    std::cerr << "iiwa-ocp: " << path << ": " << file.error << "\n";
    return shell::code(shell::ExitCode::BadUsage);
  }
  FddpSolver solver(iiwa14_robot());
  for (const ProblemSpec& spec : file.problems) {
    Timings t;
    const Status status = solve_repeatedly(solver, spec, repeat, t);
    if (status == Status::InvalidInput) {
      std::cerr << "iiwa-ocp: " << path << ": problem '" << spec.name << "': rejected by the solver\n";
      return shell::code(shell::ExitCode::BadUsage);
    }
    std::cout << report(spec, solver, status, repeat, t).dump() << "\n";
  }
  return shell::code(shell::ExitCode::Ok);
}
