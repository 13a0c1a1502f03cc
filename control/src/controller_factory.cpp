#include "control/controller_factory.hpp"

namespace control {

const char* to_string(ControllerKind k) noexcept {
  switch (k) {
    case ControllerKind::ClosedLoopMpc: return "cl";
    case ControllerKind::OpenLoopMpc: return "ol";
    case ControllerKind::Tsid: return "tsid";
  }
  return "unknown";
}

bool parse_controller_kind(std::string_view name, ControllerKind& out) noexcept {
  for (ControllerKind k : {ControllerKind::ClosedLoopMpc, ControllerKind::OpenLoopMpc, ControllerKind::Tsid})
    if (name == to_string(k)) {
      out = k;
      return true;
    }
  return false;
}

ControllerKind controller_kind(const std::string& name) {
  ControllerKind k;
  if (!parse_controller_kind(name, k)) throw task::ConfigError("unknown controller '" + name + "' (expected cl, ol or tsid)");
  return k;
}

std::unique_ptr<Controller> make_controller(const TaskConfig& task, ControllerKind kind,
                                            const solver::RobotModel& robot) {
  if (kind == ControllerKind::Tsid) return std::make_unique<TsidController>(task.tsid, task.task);
  MpcParams p = task.mpc;
  p.mode = kind == ControllerKind::ClosedLoopMpc ? MpcParams::Mode::ClosedLoop : MpcParams::Mode::OpenLoop;
  return std::make_unique<MpcController>(p, robot, task.task);
}

}  // namespace control
