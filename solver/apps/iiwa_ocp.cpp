// iiwa-ocp: solves every problem of a reference-format file (shared/reference/reach_public.json) with
// FDDP (box-FDDP when the problem has torque limits) from the stated initial guess, and prints one JSON
// object per problem and line. Exit status: 0 solved (converged or not), 2 bad command line or file.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <iostream>
#include <nlohmann/json.hpp>
#include <vector>

#include "iiwa_solver/fddp.hpp"
#include "iiwa_solver/iiwa_robot.hpp"
#include "iiwa_solver/problem_json.hpp"

namespace {

using namespace iiwa_solver;

template <typename V>
nlohmann::json to_json(const V& v) {
  nlohmann::json a = nlohmann::json::array();
  for (int i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Solve the optimal control problems of a reference-format JSON file with FDDP"};
  std::string path;
  int repeat = 1;
  app.add_option("--problem", path, "problem file (format of shared/reference/reach_public.json)")->required();
  app.add_option("--repeat", repeat, "solve each problem this many times; solve_us is the median")
      ->check(CLI::Range(1, 100000));
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }

  const ProblemFile file = read_problem_file(path);
  if (!file.ok()) {
    std::cerr << "iiwa-ocp: " << path << ": " << file.error << "\n";
    return 2;
  }

  const RobotModel& robot = iiwa14_robot();
  FddpSolver solver(robot);
  for (const ProblemSpec& spec : file.problems) {
    const OcpProblem& pr = *spec.problem;
    if (solver.init(pr, spec.options) != Status::Ok) {
      std::cerr << "iiwa-ocp: " << path << ": problem '" << spec.name << "': rejected by the solver\n";
      return 2;
    }
    // Initial guess 'quasi_static': xs = x0, us = g(q0), passed as infeasible.
    std::vector<VectorX> xs(static_cast<std::size_t>(pr.N + 1), pr.x0);
    std::vector<VectorU> us(static_cast<std::size_t>(pr.N));
    VectorU g;
    robot.gravity(pr.x0.head<kNq>(), g);
    std::fill(us.begin(), us.end(), g);

    std::vector<double> times;
    Status status = Status::NotInitialised;
    for (int r = 0; r < repeat; ++r) {
      if (r > 0) solver.init(pr, spec.options);
      const auto t0 = std::chrono::steady_clock::now();
      status = solver.solve(xs, us, false);
      const auto t1 = std::chrono::steady_clock::now();
      times.push_back(std::chrono::duration<double, std::micro>(t1 - t0).count());
    }
    std::sort(times.begin(), times.end());
    const double solve_us = times[times.size() / 2];

    const SolveInfo& info = solver.info();
    const VectorX& xN = solver.xs().back();
    Vector3 ee;
    robot.ee_position(xN.head<kNq>(), ee);
    nlohmann::json out;
    out["name"] = spec.name;
    out["converged"] = status == Status::Converged;
    out["iterations"] = info.iterations;
    out["cost"] = info.cost;
    out["ee_final"] = to_json(ee);
    out["us_0"] = to_json(solver.us().front());
    out["stop"] = info.stop;
    out["solve_us"] = solve_us;
    out["status"] = to_string(status);
    out["xs_N"] = to_json(xN);
    std::cout << out.dump() << "\n";
  }
  return 0;
}
