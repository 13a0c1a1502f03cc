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

namespace generic {

template <int N>
std::unique_ptr<Controller<N>> make_controller(const TaskConfig<N>& task, ControllerKind kind,
                                               const solver::generic::RobotModel<N>& robot) {
  if (kind == ControllerKind::Tsid) return std::make_unique<TsidController<N>>(task.tsid, task.task, robot);
  MpcParams<N> p = task.mpc;
  p.mode = kind == ControllerKind::ClosedLoopMpc ? MpcParams<N>::Mode::ClosedLoop : MpcParams<N>::Mode::OpenLoop;
  return std::make_unique<MpcController<N>>(p, robot, task.task);
}

#define CONTROL_FACTORY(n)                                                                                   \
  template std::unique_ptr<Controller<n>> make_controller<n>(const TaskConfig<n>&, ControllerKind,          \
                                                             const solver::generic::RobotModel<n>&);
SOLVER_JOINT_COUNTS(CONTROL_FACTORY)
#undef CONTROL_FACTORY

}  // namespace generic

}  // namespace control
