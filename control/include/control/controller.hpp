// The controllers' common interface.
//
// A control cycle asks the controller for a Command: the whole joint torque it wants (gravity
// included) and the gravity torque g it assumed. The transport decides what goes on the wire: the
// KUKA controller compensates gravity itself, so FRI is sent tau - g (Kleff et al. eq. 17-18); a bus
// of drives that carries the whole torque is sent tau. The command guard (command_guard.hpp) sits
// between the controller and the transport: it checks the measurement before feedback() and the
// command after it, and replaces a Fallback by the damped hold.
//
// The cycle is split as in a real-time iteration (acados' RTI): feedback() turns the measurement
// into the command as fast as possible; prepare() does the rest of the work for the next cycle after
// the command has been sent. A controller without such a split does everything in feedback().
// Both are noexcept and allocation-free; init() may allocate (before the loop).
// Generic over the robot's joint count N (namespace generic, as the solver; solver/types.hpp): the names
// without a template argument are the 7-joint ones.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <solver/types.hpp>

namespace control {

enum class TickStatus {
  Ok,
  Fallback,  // the measurement or the computed torque was not usable: the caller applies the safe hold
};
const char* to_string(TickStatus s) noexcept;

namespace generic {

template <int N>
struct JointState {
  solver::generic::VectorQ<N> q;
  solver::generic::VectorQ<N> v;
};

template <int N>
struct Command {
  using VectorQ = solver::generic::VectorQ<N>;
  VectorQ tau = VectorQ::Zero();      // whole joint torque (gravity included), N m
  VectorQ gravity = VectorQ::Zero();  // g(q) the controller assumed; tau - gravity for a robot that adds g
};

template <int N>
class Controller {
 public:
  using VectorQ = solver::generic::VectorQ<N>;
  using JointState = generic::JointState<N>;
  using Command = generic::Command<N>;

  virtual ~Controller() = default;
  virtual const char* name() const noexcept = 0;
  // Prepares for a run starting at x0 (may allocate: called before the real-time loop).
  virtual bool init(const JointState& x0) = 0;
  // The measurement of time t (s since init) in, the command out. On Fallback `cmd` is still finite
  // (zero additional torque: tau = gravity), but the caller must apply its safe hold.
  virtual TickStatus feedback(double t, const JointState& measured, Command& cmd) noexcept = 0;
  // The work for the next cycle, after the command was sent (default: nothing).
  virtual void prepare() noexcept {}
  // The last cycle's work was cut by the controller's compute budget (the best available policy used).
  virtual bool last_budget_cut() const noexcept { return false; }
  // After the run: what the controller counted, added to the program's report section (default: nothing).
  virtual void report(nlohmann::json& section) const { (void)section; }

  // feedback() + prepare(); tau_cmd = tau - gravity (what a robot that compensates gravity is sent).
  TickStatus tick(double t, const JointState& measured, VectorQ& tau_cmd) noexcept {
    Command c;
    const TickStatus s = feedback(t, measured, c);
    prepare();
    tau_cmd = c.tau - c.gravity;
    return s;
  }
};

}  // namespace generic

// The 7-joint names.
using solver::VectorQ;
using JointState = generic::JointState<7>;
using Command = generic::Command<7>;
using Controller = generic::Controller<7>;

}  // namespace control
