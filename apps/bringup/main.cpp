// iiwa-mpc-bringup: iiwa-mpc with its bring-up and test hooks, for a machine without a robot and for the
// fault campaign; never deployed on a robot. The same program (apps/iiwa_mpc/program.hpp: options,
// start-up, loop, report), plus
//   --transport sim        the simulated arm in-process (sim/, the task file's sim and push sections),
//                          also with --pace none (cycles back to back: soak tests);
//   --inject-fault SPEC    faults inside the controller (fault_hooks.hpp: nan, stall, spike), repeatable.
#include <iostream>
#include <loop/sim_transport.hpp>
#include <shell/program_task.hpp>
#include <sim/robot_sim.hpp>

#include "../iiwa_mpc/program.hpp"
#include "fault_hooks.hpp"

namespace {

// The simulated arm (N joints) of the task file (its sim and push sections), built before the transport that
// steps it and destroyed after it.
template <int N>
struct SimArm {
  explicit SimArm(const shell::generic::ProgramTask<N>& pt) : arm(pt.sim.config) {
    if (pt.sim.has_push) arm.set_push(pt.sim.push);
  }
  sim::generic::RobotSim<N> arm;
};

// The simulated arm in-process, owned by its transport.
template <int N>
class OwningSimTransport final : private SimArm<N>, public loop::generic::ForwardingTransport<N> {
 public:
  explicit OwningSimTransport(const shell::generic::ProgramTask<N>& pt)
      : SimArm<N>(pt),
        loop::generic::ForwardingTransport<N>(std::make_unique<loop::generic::SimTransport<N>>(
            SimArm<N>::arm, pt.task.initial, pt.sim.velocity_cutoff_hz)) {}
};

class SimKind final : public iiwa_mpc::TransportKindOf<SimKind> {
 public:
  const char* name() const noexcept override { return "sim"; }
  const char* help() const noexcept override { return "sim: the simulated arm in-process (bring-up without a robot)"; }
  void add_options(CLI::App&) override {}
  // The task file's sim and push sections, the arm stepping once per control period.
  template <int N>
  std::unique_ptr<loop::generic::Transport<N>> make_for(const control::generic::TaskConfig<N>& task,
                                                        const task::ConfigDocument& doc) const {
    shell::generic::ProgramTask<N> pt = shell::generic::read_program_task<N>(doc, *task.robot);  // the controller's robot
    if (!shell::set_control_period(pt, task.control_period_s)) throw std::invalid_argument("the control period does not fit the task");
    return std::make_unique<OwningSimTransport<N>>(pt);
  }
};

class FaultHooks final : public iiwa_mpc::HooksOf<FaultHooks> {
 public:
  void add_options(CLI::App& app) override {
    app.add_option("--inject-fault", specs_,
                   "TEST HOOK, never on a robot: a fault inside the controller, nan,start=S[,dur=D] (NaN command), "
                   "stall,start=S[,dur=D][,ms=M] (M ms of compute), spike,start=S[,dur=D][,rad=R][,joint=J] (R rad on "
                   "joint J's measurement); times in s of robot time; repeatable (apps/bringup/fault_hooks.hpp)")
        ->group("Test hooks (fault injection)");
  }
  template <int N>
  bool wrap_for(std::unique_ptr<control::generic::Controller<N>>& controller,
                std::unique_ptr<loop::generic::Transport<N>>& transport, double period_s, std::string& error) {
    std::vector<bringup::HookFault> faults;
    for (const std::string& text : specs_) {
      bringup::HookFault f;
      if (!bringup::parse_hook_fault(text, N, f, error))
        return error = "--inject-fault: " + error, false;
      faults.push_back(f);
    }
    if (faults.empty()) return true;
    controller = std::make_unique<bringup::generic::FaultInjectingController<N>>(std::move(controller), faults);
    transport = std::make_unique<bringup::generic::FaultInjectingTransport<N>>(std::move(transport), faults, period_s);
    std::cerr << "iiwa-mpc-bringup: TEST HOOK: " << faults.size() << " injected fault(s) enabled (--inject-fault)\n";
    return true;
  }

 private:
  std::vector<std::string> specs_;
};

constexpr const char* kHelp =
    "iiwa-mpc-bringup: iiwa-mpc with the in-process simulated arm (--transport sim) and fault injection "
    "(--inject-fault); never on a robot. Example:\n"
    "  iiwa-mpc-bringup --transport sim --duration 10 --rt warn --report report.json";

}  // namespace

int main(int argc, char** argv) {
  iiwa_mpc::ProgramSpec spec = iiwa_mpc::deployable_program("iiwa-mpc-bringup", kHelp);
  spec.transports.insert(spec.transports.begin(), std::make_unique<SimKind>());
  spec.hooks = std::make_unique<FaultHooks>();
  spec.offers_unpaced = true;
  return iiwa_mpc::run_program(spec, argc, argv);
}
