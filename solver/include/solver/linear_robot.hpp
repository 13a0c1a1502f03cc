// An affine "robot" for tests and as a mock peer of the generated dynamics:
//   a(q, v, u) = Aq q + Av v + B u + a0,   p(q) = C q + p0 (so the ee linear velocity is C v and the
//   frame does not rotate),
//   g(q) = G q + g0.
// With quadratic costs the optimal control problem is an LQ problem, which FDDP solves in one step.
// For the status tests the model can lie: derivative_scale multiplies the reported da/du, and
// nan_in_dynamics makes the dynamics and their derivatives return NaN (a diverging rollout).
#pragma once

#include "solver/robot_model.hpp"

namespace solver {

class LinearRobot final : public RobotModel {
 public:
  MatrixQ Aq = MatrixQ::Zero();
  MatrixQ Av = MatrixQ::Zero();
  MatrixQ B = MatrixQ::Identity();
  VectorQ a0 = VectorQ::Zero();
  Matrix3Q C = Matrix3Q::Zero();
  Vector3 p0 = Vector3::Zero();
  MatrixQ G = MatrixQ::Zero();
  VectorQ g0 = VectorQ::Zero();
  double derivative_scale = 1.0;  // scales the reported da/du (1: truthful)
  bool nan_in_dynamics = false;   // the dynamics return NaN

  void forward_dynamics(const VectorQ& q, const VectorQ& v, const VectorU& tau,
                        VectorQ& a) const noexcept override;
  void forward_dynamics_derivatives(const VectorQ& q, const VectorQ& v, const VectorU& tau, VectorQ& a,
                                    MatrixQ& da_dq, MatrixQ& da_dv, MatrixQ& Minv) const noexcept override;
  // tau = B^-1 (a - Aq q - Av v - a0) (B must be invertible).
  void inverse_dynamics(const VectorQ& q, const VectorQ& v, const VectorQ& a, VectorU& tau) const noexcept override;
  // M = B^-1 and nle = -B^-1 (Aq q + Av v + a0), so that a = M^-1 (tau - nle) (B must be invertible).
  void mass_matrix(const VectorQ& q, MatrixQ& M) const noexcept override;
  void nonlinear_effects(const VectorQ& q, const VectorQ& v, VectorQ& nle) const noexcept override;
  void ee_position(const VectorQ& q, Vector3& p) const noexcept override;
  void ee_jacobian(const VectorQ& q, Vector3& p, Matrix6Q& J) const noexcept override;
  void ee_linear_velocity(const VectorQ& q, const VectorQ& v, Vector3& p, Vector3& vel) const noexcept override;
  void ee_linear_velocity_derivatives(const VectorQ& q, const VectorQ& v, Vector3& vel, Matrix3Q& dvel_dq,
                                      Matrix3Q& dvel_dv) const noexcept override;
  void gravity(const VectorQ& q, VectorQ& g) const noexcept override;
  void gravity_derivatives(const VectorQ& q, VectorQ& g, MatrixQ& dg_dq) const noexcept override;
};

}  // namespace solver
