// The real-time iteration split of the MPC tick (control/mpc.hpp, solver/fddp.hpp) and the compute
// budget: the feedback phase is the prepared policy at the measurement and nothing else; a failed
// preparation falls back for one tick and the next preparation restarts; a slow node is cut at the
// budget and counted.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <solver/iiwa_robot.hpp>
#include <vector>

#include "control/mpc.hpp"
#include "control/task_config.hpp"

namespace {

using control::JointState;
using control::MpcController;
using control::MpcParams;
using control::VectorQ;
using solver::Status;
using solver::VectorU;
using solver::VectorX;
using Clock = std::chrono::steady_clock;

MpcParams params(MpcParams::Mode mode) {
  MpcParams p = control::load_task_config(IIWA_DEFAULT_TASK).mpc;
  p.mode = mode;
  return p;
}

JointState start() { return control::load_task_config(IIWA_DEFAULT_TASK).initial; }

// The task of the default task file (robot/tasks/pick_place.yaml).
std::shared_ptr<const task::Task> pick_place() { return control::load_task_config(IIWA_DEFAULT_TASK).task; }

// The iiwa behind a RobotModel the tests can override piecewise: every routine forwards to the generated
// model; node_derivatives stays RobotModel's composition of the routines (a test overrides it to use the
// fused pass).
class WrappedIiwa : public solver::RobotModel {
 public:
  void forward_dynamics(const VectorQ& q, const VectorQ& v, const VectorU& tau, VectorQ& a) const noexcept override {
    r_.forward_dynamics(q, v, tau, a);
  }
  void forward_dynamics_derivatives(const VectorQ& q, const VectorQ& v, const VectorU& tau, VectorQ& a,
                                    solver::MatrixQ& da_dq, solver::MatrixQ& da_dv,
                                    solver::MatrixQ& Minv) const noexcept override {
    r_.forward_dynamics_derivatives(q, v, tau, a, da_dq, da_dv, Minv);
  }
  void inverse_dynamics(const VectorQ& q, const VectorQ& v, const VectorQ& a, VectorU& tau) const noexcept override {
    r_.inverse_dynamics(q, v, a, tau);
  }
  void mass_matrix(const VectorQ& q, solver::MatrixQ& M) const noexcept override { r_.mass_matrix(q, M); }
  void nonlinear_effects(const VectorQ& q, const VectorQ& v, VectorQ& h) const noexcept override {
    r_.nonlinear_effects(q, v, h);
  }
  void ee_position(const VectorQ& q, solver::Vector3& p) const noexcept override { r_.ee_position(q, p); }
  void ee_jacobian(const VectorQ& q, solver::Vector3& p, solver::Matrix6Q& J) const noexcept override {
    r_.ee_jacobian(q, p, J);
  }
  void ee_linear_velocity(const VectorQ& q, const VectorQ& v, solver::Vector3& p,
                          solver::Vector3& vel) const noexcept override {
    r_.ee_linear_velocity(q, v, p, vel);
  }
  void ee_linear_velocity_derivatives(const VectorQ& q, const VectorQ& v, solver::Vector3& vel,
                                      solver::Matrix3Q& dq, solver::Matrix3Q& dv) const noexcept override {
    r_.ee_linear_velocity_derivatives(q, v, vel, dq, dv);
  }
  void gravity(const VectorQ& q, VectorQ& g) const noexcept override { r_.gravity(q, g); }
  void gravity_derivatives(const VectorQ& q, VectorQ& g, solver::MatrixQ& dg) const noexcept override {
    r_.gravity_derivatives(q, g, dg);
  }

 protected:
  const solver::RobotModel& r_ = solver::iiwa14_robot();
};

// The iiwa, except that the dynamics become NaN while `poisoned` is set (a fault inside the solver).
class PoisonableRobot final : public WrappedIiwa {
 public:
  bool poisoned = false;
  void forward_dynamics(const VectorQ& q, const VectorQ& v, const VectorU& tau, VectorQ& a) const noexcept override {
    WrappedIiwa::forward_dynamics(q, v, tau, a);
    if (poisoned) a(3) = std::nan("");
  }
  void forward_dynamics_derivatives(const VectorQ& q, const VectorQ& v, const VectorU& tau, VectorQ& a,
                                    solver::MatrixQ& da_dq, solver::MatrixQ& da_dv,
                                    solver::MatrixQ& Minv) const noexcept override {
    WrappedIiwa::forward_dynamics_derivatives(q, v, tau, a, da_dq, da_dv, Minv);
    if (poisoned) a(3) = std::nan("");
  }
};

// A moving closed loop: the arm follows the commanded policy crudely (the state is advanced by the
// plan), so the measurement differs from the prediction every tick.
JointState perturbed(const JointState& x, int k) {
  JointState m = x;
  m.q(1) += 2e-3 * std::sin(0.3 * k);
  m.v(2) += 0.02 * std::cos(0.2 * k);
  return m;
}

// feedback(): u0 = u_0 - k_0 - K_0 (x^ - x_0) with the gains stored by the last preparation (the
// project's sign: Crocoddyl's and acados' k, K are these negated), computed here from the solver's
// public 7x14 K, and the feedback phase changes nothing in the solver.
TEST(MpcRti, FeedbackIsThePreparedPolicyAtTheMeasurement) {
  MpcController c(params(MpcParams::Mode::ClosedLoop), solver::iiwa14_robot(), pick_place());
  const JointState x0 = start();
  ASSERT_TRUE(c.init(x0));
  const auto& s = c.solver();
  JointState x = x0;
  for (int k = 1; k <= 20; ++k) {
    x = perturbed(x0, k);
    ASSERT_TRUE(s.direction_ready());
    const VectorU u_bar = s.us()[0];
    const VectorX x_bar = s.xs()[0];
    const VectorU k0 = s.feedforward(0);
    const solver::MatrixUX K0 = s.feedback(0);
    const std::vector<VectorX> xs(s.xs().begin(), s.xs().end());
    const int derivative_passes = s.info().derivative_passes;
    VectorX xm;
    xm << x.q, x.v;
    const VectorU expected = u_bar - k0 - K0 * (xm - x_bar);
    control::Command cmd;
    ASSERT_EQ(c.feedback(1e-3 * k, x, cmd), control::TickStatus::Ok) << "tick " << k;
    EXPECT_LT((c.last_tick().u0 - expected).norm(), 1e-10 * (1.0 + expected.norm())) << "tick " << k;
    EXPECT_GT((K0 * (xm - x_bar)).norm(), 1e-3) << "the measurement must move u0 (tick " << k << ")";
    EXPECT_EQ(cmd.tau, c.last_tick().u0);
    // Nothing was evaluated: the trajectory and the work counters are those of the preparation.
    EXPECT_EQ(s.info().derivative_passes, derivative_passes);
    for (std::size_t i = 0; i < xs.size(); ++i) ASSERT_EQ(s.xs()[i], xs[i]);
    c.prepare();
    ASSERT_EQ(c.last_tick().solver_status, Status::Ok) << "tick " << k;
  }
  EXPECT_EQ(c.stats().ticks, 20u);
  EXPECT_EQ(c.stats().fallback_ticks, 0u);
  EXPECT_EQ(c.stats().budget_cuts, 0u);
}

// Solver level: k_0, K_0 do not depend on x0 (multiple shooting: x0 only opens the gap f_0), and the
// rollout of the prepared direction from x^ starts with exactly first_control(x^).
TEST(MpcRti, GainsDoNotDependOnTheMeasurementAndTheStepStartsWithTheFeedback) {
  MpcController c(params(MpcParams::Mode::ClosedLoop), solver::iiwa14_robot(), pick_place());
  ASSERT_TRUE(c.init(start()));
  solver::FddpSolver s(solver::iiwa14_robot());
  ASSERT_EQ(s.init(c.solver().problem(), c.solver().options()), Status::Ok);
  const std::vector<VectorX> xs(c.solver().xs().begin(), c.solver().xs().end());
  const std::vector<VectorU> us(c.solver().us().begin(), c.solver().us().end());
  ASSERT_EQ(s.solve(xs, us, false, 0), Status::MaxIterations);  // the warm start, no iteration
  ASSERT_EQ(s.prepare_direction(), Status::Ok);
  const VectorU k0 = s.feedforward(0);
  const solver::MatrixUX K0 = s.feedback(0);
  VectorX xm = xs[0];
  xm(8) += 0.05;
  xm(1) -= 0.01;
  ASSERT_EQ(s.set_x0(xm), Status::Ok);
  ASSERT_EQ(s.prepare_direction(), Status::Ok);  // the same trajectory, another x0
  EXPECT_EQ(s.feedforward(0), k0);
  EXPECT_EQ(s.feedback(0), K0);
  VectorU u;
  s.first_control(xm, u);
  ASSERT_EQ(s.apply_direction(), Status::Ok);
  EXPECT_EQ(s.xs()[0], xm);
  EXPECT_EQ(s.us()[0], u);  // bitwise
  EXPECT_FALSE(s.direction_ready());
  // Without a prepared direction the policy is the feedback gains alone.
  VectorU u_fb;
  s.first_control(xm, u_fb);
  EXPECT_EQ(u_fb, s.us()[0]);  // x^ = x_0 now
}

// A NaN in the preparation: the next feedback falls back (finite zero command, counted), the
// preparation after it restarts from the quasi-static guess at the measurement, and the tick after
// that is an MPC tick again.
TEST(MpcRti, NonFinitePreparationFallsBackOnceAndTheNextPreparationRestarts) {
  for (auto mode : {MpcParams::Mode::ClosedLoop, MpcParams::Mode::OpenLoop}) {
    PoisonableRobot robot;
    MpcController c(params(mode), robot, pick_place());
    const JointState x0 = start();
    ASSERT_TRUE(c.init(x0));
    control::Command cmd;
    for (int k = 1; k <= 5; ++k) {
      ASSERT_EQ(c.feedback(1e-3 * k, perturbed(x0, k), cmd), control::TickStatus::Ok);
      c.prepare();
    }
    ASSERT_EQ(c.feedback(6e-3, perturbed(x0, 6), cmd), control::TickStatus::Ok);
    robot.poisoned = true;
    c.prepare();
    robot.poisoned = false;
    EXPECT_EQ(c.stats().prepare_failures, 1u) << c.name();
    EXPECT_EQ(c.last_tick().solver_status, Status::NonFinite) << c.name();
    cmd.tau.setConstant(5.0);
    EXPECT_EQ(c.feedback(7e-3, perturbed(x0, 7), cmd), control::TickStatus::Fallback) << c.name();
    EXPECT_TRUE(cmd.tau.isZero());
    EXPECT_TRUE(cmd.gravity.isZero());
    EXPECT_EQ(c.stats().fallback_ticks, 1u);
    c.prepare();  // the restart
    EXPECT_EQ(c.stats().restarts, 1u);
    EXPECT_TRUE(c.solver().direction_ready());
    for (int k = 8; k <= 30; ++k) {
      ASSERT_EQ(c.feedback(1e-3 * k, perturbed(x0, k), cmd), control::TickStatus::Ok) << c.name() << " tick " << k;
      EXPECT_TRUE(cmd.tau.allFinite());
      EXPECT_LT((cmd.tau - cmd.gravity).norm(), 50.0) << c.name() << " tick " << k;
      c.prepare();
      ASSERT_EQ(c.last_tick().solver_status, Status::Ok) << c.name() << " tick " << k;
    }
    EXPECT_EQ(c.stats().fallback_ticks, 1u);
    EXPECT_EQ(c.stats().prepare_failures, 1u);
  }
}

// A bad measurement is a fallback for its tick only: the solver is untouched, the preparation moves
// the warm start on, and the next good measurement is an MPC tick.
TEST(MpcRti, NonFiniteMeasurementIsOneFallbackTick) {
  MpcController c(params(MpcParams::Mode::ClosedLoop), solver::iiwa14_robot(), pick_place());
  const JointState x0 = start();
  ASSERT_TRUE(c.init(x0));
  control::Command cmd;
  JointState bad = x0;
  bad.v(4) = std::nan("");
  EXPECT_EQ(c.feedback(1e-3, bad, cmd), control::TickStatus::Fallback);
  c.prepare();
  EXPECT_EQ(c.stats().prepare_failures, 0u);
  EXPECT_EQ(c.feedback(2e-3, x0, cmd), control::TickStatus::Ok);
  c.prepare();
  EXPECT_EQ(c.stats().fallback_ticks, 1u);
  EXPECT_EQ(c.stats().restarts, 0u);
}

// A cycle whose measurement the guard kept from the controller calls prepare() without feedback():
// no step from a stale measurement, the warm start moves on by one period, the next tick is normal.
TEST(MpcRti, PrepareWithoutFeedbackOnlyMovesTheWarmStartOn) {
  MpcController c(params(MpcParams::Mode::ClosedLoop), solver::iiwa14_robot(), pick_place());
  const JointState x0 = start();
  ASSERT_TRUE(c.init(x0));
  control::Command cmd;
  ASSERT_EQ(c.feedback(1e-3, perturbed(x0, 1), cmd), control::TickStatus::Ok);
  c.prepare();
  const VectorX x_before = c.solver().xs()[0];
  c.prepare();  // no feedback this cycle
  EXPECT_EQ(c.last_tick().iterations, 0);  // no step
  EXPECT_EQ(c.last_tick().solver_status, Status::Ok);
  EXPECT_TRUE(c.solver().direction_ready());
  EXPECT_NE(c.solver().xs()[0], x_before);  // shifted by one period
  ASSERT_EQ(c.feedback(3e-3, perturbed(x0, 3), cmd), control::TickStatus::Ok);
  c.prepare();
  EXPECT_EQ(c.last_tick().iterations, 1);
  EXPECT_EQ(c.stats().fallback_ticks, 0u);
  EXPECT_EQ(c.stats().prepare_failures, 0u);
}

// --- The compute budget ------------------------------------------------------------------------

struct SlowNodes {
  int node = -1;  // -1: every node
  std::chrono::microseconds delay{0};
  std::atomic<int> calls{0};
};

void busy_wait(std::chrono::microseconds d) noexcept {
  const Clock::time_point end = Clock::now() + d;
  while (Clock::now() < end) {
  }
}

void slow_node_hook(int node, void* user) noexcept {
  auto* s = static_cast<SlowNodes*>(user);
  if (s->node < 0 || node == s->node) {
    s->calls.fetch_add(1, std::memory_order_relaxed);
    busy_wait(s->delay);
  }
}

// Every node's linearisation takes 100 us (the uncut tick: >= 31 of them, 3.1 ms); with a budget of
// 500 us the tick ends within the budget plus one node's work (and a small remainder: the values of
// the rollout's remaining nodes, the shift, the weights), each tick is counted as a budget cut, and the
// feedback keeps commanding the best available policy. The bound is checked on the fastest of the
// ticks (a shared machine may preempt any one of them); without the cut every tick takes > 3 ms.
TEST(MpcRti, SlowNodesAreCutAtTheBudgetAndCounted) {
  MpcParams p = params(MpcParams::Mode::ClosedLoop);
  p.iteration_cutoff_s = 500e-6;
  MpcController c(p, solver::iiwa14_robot(), pick_place());
  const JointState x0 = start();
  ASSERT_TRUE(c.init(x0));
  SlowNodes slow;
  slow.delay = std::chrono::microseconds(100);
  c.set_node_hook(slow_node_hook, &slow);
  double fastest_us = 1e300;
  control::Command cmd;
  for (int k = 1; k <= 8; ++k) {
    const Clock::time_point t0 = Clock::now();
    ASSERT_EQ(c.feedback(1e-3 * k, perturbed(x0, k), cmd), control::TickStatus::Ok) << "tick " << k;
    c.prepare();
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    fastest_us = std::min(fastest_us, us);
    EXPECT_TRUE(c.last_tick().budget_cut) << "tick " << k;
    EXPECT_TRUE(cmd.tau.allFinite());
  }
  EXPECT_EQ(c.stats().budget_cuts, 8u);
  EXPECT_EQ(c.stats().fallback_ticks, 0u);
  EXPECT_LT(fastest_us, 500.0 + 100.0 + 150.0);
  EXPECT_LT(slow.calls.load(), 8 * 8);  // ~5-6 slow linearisations per tick, not 31
  // Without the slow nodes a complete preparation restores the full policy (a normal tick takes
  // ~0.1 ms; the first of these ticks that is not preempted past the budget completes).
  c.set_node_hook(nullptr, nullptr);
  bool complete = false;
  for (int k = 9; k <= 20 && !complete; ++k) {
    ASSERT_EQ(c.feedback(1e-3 * k, perturbed(x0, k), cmd), control::TickStatus::Ok);
    c.prepare();
    complete = !c.last_tick().budget_cut && c.solver().direction_ready();
  }
  EXPECT_TRUE(complete);
}

// One node that alone takes longer than the budget (a 6 ms stall against a 4 ms budget, far above a
// normal tick's ~0.1 ms): that tick is cut right after the node, counted, and the ticks after it are
// complete. On a loaded machine another tick may be preempted past the budget; it is then cut too, and
// counted, which is right: a tick other than the stalled one may be cut only if it took the budget.
TEST(MpcRti, OneSlowNodeIsOneBudgetCut) {
  MpcParams p = params(MpcParams::Mode::ClosedLoop);
  p.iteration_cutoff_s = 4e-3;
  MpcController c(p, solver::iiwa14_robot(), pick_place());
  const JointState x0 = start();
  ASSERT_TRUE(c.init(x0));
  SlowNodes slow;
  slow.node = 7;
  slow.delay = std::chrono::microseconds(6000);
  control::Command cmd;
  unsigned preempted = 0;
  for (int k = 1; k <= 6; ++k) {
    c.set_node_hook(k == 3 ? slow_node_hook : nullptr, &slow);
    const Clock::time_point t0 = Clock::now();
    ASSERT_EQ(c.feedback(1e-3 * k, perturbed(x0, k), cmd), control::TickStatus::Ok) << "tick " << k;
    c.prepare();
    const double us = std::chrono::duration<double, std::micro>(Clock::now() - t0).count();
    if (k == 3) {
      EXPECT_TRUE(c.last_tick().budget_cut) << us << " us";
      EXPECT_FALSE(c.solver().direction_ready());  // cut before the backward pass: the last gains stay
    } else if (c.last_tick().budget_cut) {
      EXPECT_GE(us, 4000.0) << "tick " << k << " cut within the budget";
      ++preempted;
    }
  }
  EXPECT_EQ(slow.calls.load(), 1);
  EXPECT_EQ(c.stats().budget_cuts, 1u + preempted);
  EXPECT_EQ(c.stats().fallback_ticks, 0u);
}

// The iiwa with the fused node routine, counting the calls of the separate kinematic routines (the
// cost terms' fallback when a node's robot quantities are not those of its point).
class CountingRobot final : public WrappedIiwa {
 public:
  mutable int separate_calls = 0;
  void ee_jacobian(const VectorQ& q, solver::Vector3& p, solver::Matrix6Q& J) const noexcept override {
    ++separate_calls;
    WrappedIiwa::ee_jacobian(q, p, J);
  }
  void ee_linear_velocity_derivatives(const VectorQ& q, const VectorQ& v, solver::Vector3& vel,
                                      solver::Matrix3Q& dq, solver::Matrix3Q& dv) const noexcept override {
    ++separate_calls;
    WrappedIiwa::ee_linear_velocity_derivatives(q, v, vel, dq, dv);
  }
  void gravity_derivatives(const VectorQ& q, VectorQ& g, solver::MatrixQ& dg) const noexcept override {
    ++separate_calls;
    WrappedIiwa::gravity_derivatives(q, g, dg);
  }
  void node_derivatives(const VectorQ& q, const VectorQ& v, const VectorU& tau, solver::NodeDynamics& dyn,
                        solver::NodeKinematics& kin) const noexcept override {
    r_.node_derivatives(q, v, tau, dyn, kin);  // the fused pass
  }
};

// With the interpolating warm start the cost terms of the shifted nodes read the interpolated robot
// quantities (fddp.hpp, shift_warm_start): per tick only the terminal node evaluates the separate
// routines (ee_jacobian, ee_linear_velocity_derivatives, gravity_derivatives: at most 3 calls), where
// every node did before (3 N).
TEST(MpcRti, TheShiftedNodesCostTermsNeedNoSeparateKinematicPass) {
  const CountingRobot robot;
  MpcController c(params(MpcParams::Mode::ClosedLoop), robot, pick_place());
  const JointState x0 = start();
  ASSERT_TRUE(c.init(x0));
  const int before = robot.separate_calls;
  constexpr int kTicks = 20;
  for (int k = 1; k <= kTicks; ++k) {
    control::Command cmd;
    ASSERT_EQ(c.feedback(1e-3 * k, perturbed(x0, k), cmd), control::TickStatus::Ok) << "tick " << k;
    c.prepare();
    ASSERT_EQ(c.last_tick().solver_status, Status::Ok) << "tick " << k;
  }
  EXPECT_LE(robot.separate_calls - before, 3 * kTicks);
  EXPECT_GT(robot.separate_calls - before, 0);  // the terminal node's
}

}  // namespace
