#include "control/controller_factory.hpp"

namespace control {

namespace {
constexpr const char* kKindNames[] = {"cl", "ol", "tsid"};  // ControllerKind's order
}  // namespace

const char* to_string(ControllerKind k) noexcept {
  const auto i = static_cast<std::size_t>(k);
  return i < std::size(kKindNames) ? kKindNames[i] : "unknown";
}

bool parse_controller_kind(std::string_view name, ControllerKind& out) noexcept {
  for (std::size_t i = 0; i < std::size(kKindNames); ++i)
    if (name == kKindNames[i]) {
      out = static_cast<ControllerKind>(i);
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
  if (kind == ControllerKind::Tsid) return std::make_unique<TsidController>(task.tsid, task.task, robot);
  MpcParams p = task.mpc;
  p.mode = kind == ControllerKind::ClosedLoopMpc ? MpcParams::Mode::ClosedLoop : MpcParams::Mode::OpenLoop;
  return std::make_unique<MpcController>(p, robot, task.task);
}

}  // namespace control
