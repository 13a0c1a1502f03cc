// The programs' exit codes, one meaning each, the same in every program of the project.
#pragma once

#include <loop/report.hpp>

namespace shell {

enum class ExitCode : int {
  Ok = 0,             // the run did its job
  Failed = 1,         // the run could not do its job (the report's status failed, a simulation that failed)
  BadUsage = 2,       // bad command line, option value or configuration file
  RealtimeSetup = 3,  // the real-time set-up failed with --rt enforce
  IoError = 4,        // a socket, interface or output file could not be opened or written
  Degraded = 5,       // the run ended but not as specified (the report's status degraded)
};

constexpr int code(ExitCode e) noexcept { return static_cast<int>(e); }

// A real-time run's status as the exit code: ok 0, degraded 5, failed 1.
ExitCode exit_code(loop::RunStatus s) noexcept;

}  // namespace shell
