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

namespace generic {

template <int Nq>
class LinearRobot final : public RobotModel<Nq> {
 public:
  MatrixQ<Nq> Aq = MatrixQ<Nq>::Zero();
  MatrixQ<Nq> Av = MatrixQ<Nq>::Zero();
  MatrixQ<Nq> B = MatrixQ<Nq>::Identity();
  VectorQ<Nq> a0 = VectorQ<Nq>::Zero();
  Matrix3Q<Nq> C = Matrix3Q<Nq>::Zero();
  Vector3 p0 = Vector3::Zero();
  MatrixQ<Nq> G = MatrixQ<Nq>::Zero();
  VectorQ<Nq> g0 = VectorQ<Nq>::Zero();
  double derivative_scale = 1.0;  // scales the reported da/du (1: truthful)
  bool nan_in_dynamics = false;   // the dynamics return NaN

  void forward_dynamics(const VectorQ<Nq>& q, const VectorQ<Nq>& v, const VectorU<Nq>& tau,
                        VectorQ<Nq>& a) const noexcept override;
  void forward_dynamics_derivatives(const VectorQ<Nq>& q, const VectorQ<Nq>& v, const VectorU<Nq>& tau, VectorQ<Nq>& a,
                                    MatrixQ<Nq>& da_dq, MatrixQ<Nq>& da_dv, MatrixQ<Nq>& Minv) const noexcept override;
  // tau = B^-1 (a - Aq q - Av v - a0) (B must be invertible).
  void inverse_dynamics(const VectorQ<Nq>& q, const VectorQ<Nq>& v, const VectorQ<Nq>& a, VectorU<Nq>& tau) const noexcept override;
  // M = B^-1 and nle = -B^-1 (Aq q + Av v + a0), so that a = M^-1 (tau - nle) (B must be invertible).
  void mass_matrix(const VectorQ<Nq>& q, MatrixQ<Nq>& M) const noexcept override;
  void nonlinear_effects(const VectorQ<Nq>& q, const VectorQ<Nq>& v, VectorQ<Nq>& nle) const noexcept override;
  void ee_position(const VectorQ<Nq>& q, Vector3& p) const noexcept override;
  void ee_jacobian(const VectorQ<Nq>& q, Vector3& p, Matrix6Q<Nq>& J) const noexcept override;
  void ee_linear_velocity(const VectorQ<Nq>& q, const VectorQ<Nq>& v, Vector3& p, Vector3& vel) const noexcept override;
  void ee_linear_velocity_derivatives(const VectorQ<Nq>& q, const VectorQ<Nq>& v, Vector3& vel, Matrix3Q<Nq>& dvel_dq,
                                      Matrix3Q<Nq>& dvel_dv) const noexcept override;
  void gravity(const VectorQ<Nq>& q, VectorQ<Nq>& g) const noexcept override;
  void gravity_derivatives(const VectorQ<Nq>& q, VectorQ<Nq>& g, MatrixQ<Nq>& dg_dq) const noexcept override;
};

}  // namespace generic

// The 7-joint robot.
using LinearRobot = generic::LinearRobot<7>;

}  // namespace solver
