#include "solver/linear_robot.hpp"

#include <Eigen/LU>
#include <limits>

namespace solver {

void LinearRobot::forward_dynamics(const VectorQ& q, const VectorQ& v, const VectorU& tau,
                                   VectorQ& a) const noexcept {
  if (nan_in_dynamics) {
    a.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  a.noalias() = Aq * q;
  a.noalias() += Av * v;
  a.noalias() += B * tau;
  a += a0;
}

void LinearRobot::inverse_dynamics(const VectorQ& q, const VectorQ& v, const VectorQ& a, VectorU& tau) const noexcept {
  if (nan_in_dynamics) {
    tau.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  VectorQ rhs = a - a0;
  rhs.noalias() -= Aq * q;
  rhs.noalias() -= Av * v;
  tau = B.partialPivLu().solve(rhs);
}

void LinearRobot::mass_matrix(const VectorQ&, MatrixQ& M) const noexcept {
  if (nan_in_dynamics) {
    M.setConstant(std::numeric_limits<double>::quiet_NaN());
    return;
  }
  M = B.partialPivLu().inverse();
}

void LinearRobot::nonlinear_effects(const VectorQ& q, const VectorQ& v, VectorQ& nle) const noexcept {
  inverse_dynamics(q, v, VectorQ::Zero(), nle);
}

void LinearRobot::forward_dynamics_derivatives(const VectorQ& q, const VectorQ& v, const VectorU& tau,
                                               VectorQ& a, MatrixQ& da_dq, MatrixQ& da_dv,
                                               MatrixQ& Minv) const noexcept {
  if (nan_in_dynamics) {
    a.setConstant(std::numeric_limits<double>::quiet_NaN());
    da_dq = da_dv = Minv = MatrixQ::Constant(std::numeric_limits<double>::quiet_NaN());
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

void LinearRobot::ee_position(const VectorQ& q, Vector3& p) const noexcept {
  p.noalias() = C * q;
  p += p0;
}

void LinearRobot::ee_jacobian(const VectorQ& q, Vector3& p, Matrix6Q& J) const noexcept {
  ee_position(q, p);
  J.topRows<3>() = C;
  J.bottomRows<3>().setZero();
}

void LinearRobot::ee_linear_velocity(const VectorQ& q, const VectorQ& v, Vector3& p,
                                     Vector3& vel) const noexcept {
  ee_position(q, p);
  vel.noalias() = C * v;
}

void LinearRobot::ee_linear_velocity_derivatives(const VectorQ& /*q*/, const VectorQ& v, Vector3& vel,
                                                 Matrix3Q& dvel_dq, Matrix3Q& dvel_dv) const noexcept {
  vel.noalias() = C * v;
  dvel_dq.setZero();
  dvel_dv = C;
}

void LinearRobot::gravity(const VectorQ& q, VectorQ& g) const noexcept {
  g.noalias() = G * q;
  g += g0;
}

void LinearRobot::gravity_derivatives(const VectorQ& q, VectorQ& g, MatrixQ& dg_dq) const noexcept {
  gravity(q, g);
  dg_dq = G;
}

}  // namespace solver
