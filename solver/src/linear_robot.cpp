#include "solver/linear_robot.hpp"

#include <Eigen/LU>
#include <limits>

namespace solver::generic {

template <int Nq>
void LinearRobot<Nq>::forward_dynamics(const VectorQ<Nq>& q, const VectorQ<Nq>& v, const VectorU<Nq>& tau,
                                   VectorQ<Nq>& a) const noexcept {
  if (nan_in_dynamics) {
    a.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  a.noalias() = Aq * q;
  a.noalias() += Av * v;
  a.noalias() += B * tau;
  a += a0;
}

template <int Nq>
void LinearRobot<Nq>::inverse_dynamics(const VectorQ<Nq>& q, const VectorQ<Nq>& v, const VectorQ<Nq>& a, VectorU<Nq>& tau) const noexcept {
  if (nan_in_dynamics) {
    tau.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  VectorQ<Nq> rhs = a - a0;
  rhs.noalias() -= Aq * q;
  rhs.noalias() -= Av * v;
  tau = B.partialPivLu().solve(rhs);
}

template <int Nq>
void LinearRobot<Nq>::mass_matrix(const VectorQ<Nq>&, MatrixQ<Nq>& M) const noexcept {
  if (nan_in_dynamics) {
    M.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  M = B.partialPivLu().inverse();
}

template <int Nq>
void LinearRobot<Nq>::nonlinear_effects(const VectorQ<Nq>& q, const VectorQ<Nq>& v, VectorQ<Nq>& nle) const noexcept {
  inverse_dynamics(q, v, VectorQ<Nq>::Zero(), nle);
}

template <int Nq>
void LinearRobot<Nq>::forward_dynamics_derivatives(const VectorQ<Nq>& q, const VectorQ<Nq>& v, const VectorU<Nq>& tau,
                                               VectorQ<Nq>& a, MatrixQ<Nq>& da_dq, MatrixQ<Nq>& da_dv,
                                               MatrixQ<Nq>& Minv) const noexcept {
  if (nan_in_dynamics) {
    a.setConstant(std::numeric_limits<double>::quiet_NaN());
    da_dq = da_dv = Minv = MatrixQ<Nq>::Constant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  a.noalias() = Aq * q;
  a.noalias() += Av * v;
  a.noalias() += B * tau;
  a += a0;
  da_dq = Aq;
  da_dv = Av;
  Minv = derivative_scale * B;
}

template <int Nq>
void LinearRobot<Nq>::ee_position(const VectorQ<Nq>& q, Vector3& p) const noexcept {
  p.noalias() = C * q;
  p += p0;
}

template <int Nq>
void LinearRobot<Nq>::ee_jacobian(const VectorQ<Nq>& q, Vector3& p, Matrix6Q<Nq>& J) const noexcept {
  ee_position(q, p);
  J.template topRows<3>() = C;
  J.template bottomRows<3>().setZero();
}

template <int Nq>
void LinearRobot<Nq>::ee_linear_velocity(const VectorQ<Nq>& q, const VectorQ<Nq>& v, Vector3& p,
                                     Vector3& vel) const noexcept {
  ee_position(q, p);
  vel.noalias() = C * v;
}

template <int Nq>
void LinearRobot<Nq>::ee_linear_velocity_derivatives(const VectorQ<Nq>& /*q*/, const VectorQ<Nq>& v, Vector3& vel,
                                                 Matrix3Q<Nq>& dvel_dq, Matrix3Q<Nq>& dvel_dv) const noexcept {
  vel.noalias() = C * v;
  dvel_dq.setZero();
  dvel_dv = C;
}

template <int Nq>
void LinearRobot<Nq>::gravity(const VectorQ<Nq>& q, VectorQ<Nq>& g) const noexcept {
  g.noalias() = G * q;
  g += g0;
}

template <int Nq>
void LinearRobot<Nq>::gravity_derivatives(const VectorQ<Nq>& q, VectorQ<Nq>& g, MatrixQ<Nq>& dg_dq) const noexcept {
  gravity(q, g);
  dg_dq = G;
}

#define SOLVER_INSTANTIATE(Nq) template class LinearRobot<Nq>;
SOLVER_JOINT_COUNTS(SOLVER_INSTANTIATE)
#undef SOLVER_INSTANTIATE

}  // namespace solver::generic
