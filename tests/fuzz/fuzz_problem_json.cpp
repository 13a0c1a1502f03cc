// The OCP problem-file reader (solver/problem_json): any text is either a set of problems or an error
// string naming the key (ProblemFile::error); nothing may escape it, and an accepted problem passes
// the solver's own validation.
#include <solver/problem_json.hpp>
#include <string>

#include "fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const solver::ProblemFile f = solver::parse_problem_text(text);
  if (f.ok()) {
    for (const auto& p : f.problems) {
      FUZZ_CHECK(p.problem != nullptr);
      FUZZ_CHECK(solver::validate_problem(*p.problem).field == nullptr);
    }
  } else {
    FUZZ_CHECK(!f.error.empty());
  }
  return 0;
}
