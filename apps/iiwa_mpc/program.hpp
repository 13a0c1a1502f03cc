// The controller program: everything iiwa-mpc does, with the transports and hooks a program offers.
// iiwa-mpc (main.cpp) offers the FRI client and the drive bus; iiwa-mpc-bringup (apps/bringup/) adds the
// in-process simulated arm and the fault injection. Both run the same start-up, loop and report:
//
//   options, task file (+ overrides), controller, transport, command guard, hooks (bring-up: fault
//   injection around the controller and the transport), the CSV log thread, the real-time set-up
//   (rt/setup.hpp), transport start (the robot's first measurement), the controller's initial solve;
//   then the loop (loop/control_loop.hpp): per cycle measurement -> guard -> controller feedback ->
//   guard -> command -> controller preparation -> log record, no allocation, lock, printing or blocking
//   I/O; then transport stop (the drive bus: shutdown, brakes on), the report and the exit code.
//
// Exit code (shell/exit_code.hpp): the report's status (ok 0, degraded 5, failed 1); 2 bad options or
// config; 3 real-time set-up failed in enforce mode; 4 transport or output error; 1 also when the
// controller cannot start from the robot's state.
#pragma once

#include <CLI/CLI.hpp>
#include <control/controller.hpp>
#include <loop/transport.hpp>
#include <memory>
#include <control/task_config.hpp>
#include <task/config_reader.hpp>
#include <string>
#include <vector>

namespace iiwa_mpc {

// The program is generic over the robot's joint count N (picked once at start-up from the --robot's dof;
// instantiated for SOLVER_JOINT_COUNTS): a transport kind and the hooks offer one overload per N, written
// once as a template (make_for<N>, wrap_for<N>) in a class deriving from TransportKindOf / HooksOf.

// A way of reaching the arm that a program offers as --transport NAME.
class TransportKind {
 public:
  virtual ~TransportKind() = default;
  virtual const char* name() const noexcept = 0;
  virtual const char* help() const noexcept = 0;
  // Its own options (--port, --can-if, ...), declared once per program.
  virtual void add_options(CLI::App& app) = 0;
  // Builds the transport for the task of an N-joint robot (its controller's sections; a transport with
  // sections of its own in the task file reads them from `doc`). Allocates; throws std::exception naming
  // the problem (also a robot this transport cannot reach).
#define IIWA_MPC_TRANSPORT_MAKE(N)                                                                                  \
  virtual std::unique_ptr<loop::generic::Transport<N>> make(const control::generic::TaskConfig<N>& task, \
                                                            const task::ConfigDocument& doc) const = 0;
  SOLVER_JOINT_COUNTS(IIWA_MPC_TRANSPORT_MAKE)
#undef IIWA_MPC_TRANSPORT_MAKE
};

// A transport kind whose make() is Kind::make_for<N>.
template <class Kind>
class TransportKindOf : public TransportKind {
 public:
#define IIWA_MPC_TRANSPORT_MAKE(N)                                                                         \
  std::unique_ptr<loop::generic::Transport<N>> make(const control::generic::TaskConfig<N>& task,           \
                                                    const task::ConfigDocument& doc) const override {      \
    return static_cast<const Kind&>(*this).template make_for<N>(task, doc);                                \
  }
  SOLVER_JOINT_COUNTS(IIWA_MPC_TRANSPORT_MAKE)
#undef IIWA_MPC_TRANSPORT_MAKE
};

// What a bring-up program adds around the controller and the transport (fault injection).
class Hooks {
 public:
  virtual ~Hooks() = default;
  virtual void add_options(CLI::App& app) = 0;
  // Wraps them after they are built; false + error for bad hook options (exit 2).
#define IIWA_MPC_HOOKS_WRAP(N)                                                                                    \
  virtual bool wrap(std::unique_ptr<control::generic::Controller<N>>& controller,                                \
                    std::unique_ptr<loop::generic::Transport<N>>& transport, double period_s, std::string& error) = 0;
  SOLVER_JOINT_COUNTS(IIWA_MPC_HOOKS_WRAP)
#undef IIWA_MPC_HOOKS_WRAP
};

// Hooks whose wrap() is H::wrap_for<N>.
template <class H>
class HooksOf : public Hooks {
 public:
#define IIWA_MPC_HOOKS_WRAP(N)                                                                                 \
  bool wrap(std::unique_ptr<control::generic::Controller<N>>& controller,                                     \
            std::unique_ptr<loop::generic::Transport<N>>& transport, double period_s, std::string& error) override { \
    return static_cast<H&>(*this).template wrap_for<N>(controller, transport, period_s, error);                \
  }
  SOLVER_JOINT_COUNTS(IIWA_MPC_HOOKS_WRAP)
#undef IIWA_MPC_HOOKS_WRAP
};

struct ProgramSpec {
  const char* name = "iiwa-mpc";
  std::string description;                               // the --help header
  std::vector<std::unique_ptr<TransportKind>> transports;  // the first is the default
  std::unique_ptr<Hooks> hooks;                          // none in the deployable program
  bool offers_unpaced = false;  // --pace none: cycles back to back (a transport the robot does not pace)
};

int run_program(const ProgramSpec& spec, int argc, char** argv);

// The deployable program: the FRI client (the default) and the drive bus (transports.cpp), no hooks.
ProgramSpec deployable_program(const char* name, std::string description);

}  // namespace iiwa_mpc
