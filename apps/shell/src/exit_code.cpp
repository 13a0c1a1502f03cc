#include "shell/exit_code.hpp"

namespace shell {

ExitCode exit_code(loop::RunStatus s) noexcept {
  switch (s) {
    case loop::RunStatus::Ok: return ExitCode::Ok;
    case loop::RunStatus::Degraded: return ExitCode::Degraded;
    case loop::RunStatus::Failed: return ExitCode::Failed;
  }
  return ExitCode::Failed;
}

}  // namespace shell
