// Reader of the reference problem format (shared/reference/reach_public.json, its "doc" object).
// Start-up code, not real-time: it allocates and uses exceptions internally, and reports every
// malformed or inconsistent input as a message naming the problem and the key.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "solver/fddp.hpp"

namespace solver {

enum class InitialGuess { QuasiStatic };

struct ProblemSpec {
  std::string name;
  std::unique_ptr<OcpProblem> problem;  // gravity_q0 references unresolved (FddpSolver::init does it)
  SolverOptions options;                // max_iterations and stop_threshold from the file
  InitialGuess initial_guess = InitialGuess::QuasiStatic;
  double reference_solve_us = 0.0;      // expected.solve_us_median (Crocoddyl's cold solve, µs); 0 if absent
};

struct ProblemFile {
  std::vector<ProblemSpec> problems;
  std::string error;  // empty when the file was read successfully
  bool ok() const { return error.empty(); }
};

ProblemFile read_problem_file(const std::string& path);
ProblemFile parse_problem_text(const std::string& text);

}  // namespace solver
