// The task file reader (control/task_config + apps/shell/program_task): any text is either a task or a
// ConfigError naming the problem; nothing else may escape (no yaml-cpp exception, no crash), and an
// accepted task is valid (its MPC parameters validate, its numbers are finite).
#include <task/config_reader.hpp>
#include <string>

#include "fuzz_target.hpp"
#include <shell/program_task.hpp>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const shell::ProgramTask t = shell::read_program_task(task::ConfigDocument(text, "fuzz.yaml"));
    FUZZ_CHECK(control::validate(t.task.mpc) == nullptr);
    FUZZ_CHECK(safety::validate(t.task.guard) == nullptr);
    FUZZ_CHECK(t.task.initial.q.allFinite() && t.task.initial.v.allFinite());
    FUZZ_CHECK(sim::RobotSim::validate(t.sim.config).empty());
  } catch (const task::ConfigError&) {
    // the expected rejection
  }
  return 0;
}
