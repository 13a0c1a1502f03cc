// Task-space inverse dynamics baseline (Kleff et al., Appendix eq. 19): one small dense QP per
// tick over the joint accelerations a (tau = M a + b is an affine bijection, so the dynamics
// equality is eliminated exactly):
//   min_a  w_task/2 |J a + Jdot v - a_task|^2 + w_post/2 |a - a_post|^2 + w_tau/2 |M a + b - g|^2
//   a_task = Kp (p* - p) - Kd pdot          (end-effector linear PD, p* = the task's target(t))
//   a_post = Kp_post (q_ref - q) - Kd_post v  (joint-space PD)
// Normal equations (w_task J^T J + w_post I + w_tau M^T M) a = w_task J^T (a_task - Jdot v)
//   + w_post a_post + w_tau M^T (g - b);  tau = M a + b;  sent: tau - g.
// No QP library: without torque bounds the problem is an unconstrained N x N SPD solve (N joints).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <solver/robot_model.hpp>
#include <task/task.hpp>

#include "control/controller.hpp"

namespace control {

namespace generic {

template <int N>
struct TsidParams {
  using VectorQ = solver::generic::VectorQ<N>;
  double kp_task = 100.0, kd_task = 20.0, w_task = 1.0;
  double kp_post = 10.0, kd_post = 6.0, w_post = 1e-2;
  double w_tau = 1e-4;
  VectorQ q_ref = VectorQ::Zero();
};

template <int N>
class TsidController final : public Controller<N> {
 public:
  using VectorQ = solver::generic::VectorQ<N>;
  using JointState = generic::JointState<N>;
  using Command = generic::Command<N>;
  using TsidParams = generic::TsidParams<N>;
  // Tracks task->target(t) (world frame) on `robot` (which must outlive the controller); throws
  // std::invalid_argument without a task.
  TsidController(const TsidParams& p, std::shared_ptr<const task::Task> task, const solver::generic::RobotModel<N>& robot);

  const char* name() const noexcept override { return "tsid"; }
  bool init(const JointState& x0) override;
  TickStatus feedback(double t, const JointState& measured, Command& cmd) noexcept override;

  // The full torque tau (gravity included) of the last tick, for comparisons.
  const VectorQ& last_torque() const noexcept { return tau_; }

 private:
  TsidParams p_;
  std::shared_ptr<const task::Task> task_;
  const solver::generic::RobotModel<N>& robot_;
  VectorQ tau_ = VectorQ::Zero();
};

}  // namespace generic

using TsidParams = generic::TsidParams<7>;
using TsidController = generic::TsidController<7>;

}  // namespace control
