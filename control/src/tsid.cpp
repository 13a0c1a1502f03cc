#include "control/tsid.hpp"

#include <Eigen/Cholesky>
#include <stdexcept>

namespace control {

namespace generic {

template <int N>
TsidController<N>::TsidController(const TsidParams& p, std::shared_ptr<const task::Task> task,
                                  const solver::generic::RobotModel<N>& robot)
    : p_(p), task_(std::move(task)), robot_(robot) {
  if (!task_) throw std::invalid_argument("TSID needs a task");
}

template <int N>
bool TsidController<N>::init(const JointState& x0) { return x0.q.allFinite() && x0.v.allFinite(); }

template <int N>
TickStatus TsidController<N>::feedback(double t, const JointState& x, Command& cmd) noexcept {
  cmd.tau.setZero();
  cmd.gravity.setZero();
  if (!x.q.allFinite() || !x.v.allFinite()) return TickStatus::Fallback;
  using MatrixQ = solver::generic::MatrixQ<N>;
  Eigen::Vector3d p;
  solver::generic::Matrix6Q<N> J6;
  robot_.ee_jacobian(x.q, p, J6);
  Eigen::Vector3d pdot;
  solver::generic::Matrix3Q<N> dv_dq, dv_dv;
  robot_.ee_linear_velocity_derivatives(x.q, x.v, pdot, dv_dq, dv_dv);
  const Eigen::Vector3d Jdot_v = dv_dq * x.v;  // d/dt (J v) at constant v = (d(Jv)/dq) v
  const auto J = J6.template topRows<3>();

  MatrixQ M;
  robot_.mass_matrix(x.q, M);
  VectorQ b, g;
  robot_.nonlinear_effects(x.q, x.v, b);
  robot_.gravity(x.q, g);

  const Eigen::Vector3d a_task = p_.kp_task * (task_->target(t) - p) - p_.kd_task * pdot;
  const VectorQ a_post = p_.kp_post * (p_.q_ref - x.q) - p_.kd_post * x.v;

  MatrixQ H = p_.w_task * J.transpose() * J + p_.w_tau * M.transpose() * M;
  H.diagonal().array() += p_.w_post;
  const VectorQ rhs = p_.w_task * J.transpose() * (a_task - Jdot_v) + p_.w_post * a_post + p_.w_tau * M.transpose() * (g - b);
  const Eigen::LLT<MatrixQ> llt(H);
  const VectorQ a = llt.solve(rhs);
  tau_ = M * a + b;
  if (llt.info() != Eigen::Success || !tau_.allFinite() || !g.allFinite()) return TickStatus::Fallback;
  cmd.tau = tau_;
  cmd.gravity = g;
  return TickStatus::Ok;
}

#define CONTROL_TSID(n) template class TsidController<n>;
SOLVER_JOINT_COUNTS(CONTROL_TSID)
#undef CONTROL_TSID

}  // namespace generic

}  // namespace control
