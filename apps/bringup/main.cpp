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

// The simulated arm of the task file (its sim and push sections), built before the transport that steps it
// and destroyed after it.
struct SimArm {
  explicit SimArm(const shell::ProgramTask& pt) : arm(pt.sim.config) {
    if (pt.sim.has_push) arm.set_push(pt.sim.push);
  }
  sim::RobotSim arm;
};

// The simulated arm in-process, owned by its transport.
class OwningSimTransport final : private SimArm, public loop::ForwardingTransport {
 public:
  explicit OwningSimTransport(const shell::ProgramTask& pt)
      : SimArm(pt),
        ForwardingTransport(std::make_unique<loop::SimTransport>(arm, pt.task.initial, pt.sim.velocity_cutoff_hz)) {}
};

class SimKind final : public iiwa_mpc::TransportKind {
 public:
  const char* name() const noexcept override { return "sim"; }
  const char* help() const noexcept override { return "sim: the simulated arm in-process (bring-up without a robot)"; }
  void add_options(CLI::App&) override {}
  // The task file's sim and push sections, the arm stepping once per control period.
  std::unique_ptr<loop::Transport> make(const control::TaskConfig& task, const task::ConfigDocument& doc) const override {
    shell::ProgramTask pt = shell::read_program_task(doc, *task.robot);  // the controller's robot
    if (!shell::set_control_period(pt, task.control_period_s)) throw std::invalid_argument("the control period does not fit the task");
    return std::make_unique<OwningSimTransport>(pt);
  }
};

class FaultHooks final : public iiwa_mpc::Hooks {
 public:
  void add_options(CLI::App& app) override {
    app.add_option("--inject-fault", specs_,
                   "TEST HOOK, never on a robot: a fault inside the controller, nan,start=S[,dur=D] (NaN command), "
                   "stall,start=S[,dur=D][,ms=M] (M ms of compute), spike,start=S[,dur=D][,rad=R][,joint=J] (R rad on "
                   "joint J's measurement); times in s of robot time; repeatable (apps/bringup/fault_hooks.hpp)")
        ->group("Test hooks (fault injection)");
  }
  bool wrap(std::unique_ptr<control::Controller>& controller, std::unique_ptr<loop::Transport>& transport,
            double period_s, std::string& error) override {
    std::vector<bringup::HookFault> faults;
    for (const std::string& text : specs_) {
      bringup::HookFault f;
      if (!bringup::parse_hook_fault(text, f, error)) return error = "--inject-fault: " + error, false;
      faults.push_back(f);
    }
    if (faults.empty()) return true;
    controller = std::make_unique<bringup::FaultInjectingController>(std::move(controller), faults);
    transport = std::make_unique<bringup::FaultInjectingTransport>(std::move(transport), faults, period_s);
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
