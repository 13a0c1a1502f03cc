// The robot as the solver sees it: forward and inverse dynamics, end-effector kinematics and the gravity torque,
// each with its first derivatives. All functions are noexcept and must not allocate.
//
// Two implementations ship with the library: GeneratedRobot<ns::Model> (generated_robot.hpp; any generated
// robot's code, e.g. Iiwa14Robot in iiwa_robot.hpp) and LinearRobot (linear_robot.hpp; an affine model used for the LQ and solver-logic tests,
// a mock peer of the real robot).
#pragma once

#include <array>

#include "solver/types.hpp"

namespace solver {

namespace generic {

// A robot's joint limits from its URDF, in joint order: position (rad or m), velocity, effort (N m or N).
template <int Nq>
struct JointLimits {
  std::array<double, kNq<Nq>> q_lower, q_upper, v_max, effort;

  // The state box (q_lower, -v_max) <= x <= (q_upper, v_max).
  void state_box(VectorX<Nq>& lower, VectorX<Nq>& upper) const noexcept {
    for (int i = 0; i < kNq<Nq>; ++i) {
      const auto j = static_cast<std::size_t>(i);
      lower(i) = q_lower[j];
      upper(i) = q_upper[j];
      lower(kNq<Nq> + i) = -v_max[j];
      upper(kNq<Nq> + i) = v_max[j];
    }
  }
};

// The end-effector and gravity terms the cost terms of a node read (each from the RobotModel call named
// beside it; a values-only evaluation fills p, vel and g alone).
template <int Nq>
struct NodeKinematics {
  Vector3 p;                  // ee_jacobian / ee_position
  Matrix6Q<Nq> J;                 // ee_jacobian (LOCAL_WORLD_ALIGNED, linear rows 0-2)
  Vector3 vel;                // ee_linear_velocity_derivatives / ee_linear_velocity
  Matrix3Q<Nq> dvel_dq, dvel_dv;  // ee_linear_velocity_derivatives
  VectorQ<Nq> g;                  // gravity_derivatives / gravity
  MatrixQ<Nq> dg_dq;              // gravity_derivatives
};

// The dynamics of one shooting node at (q, v, tau) with their partials (RobotModel::node_derivatives; the
// terms of the costs with theirs go to a NodeKinematics beside it).
template <int Nq>
struct NodeDynamics {
  VectorQ<Nq> a;                  // forward_dynamics_derivatives
  MatrixQ<Nq> da_dq, da_dv, Minv;
};

template <int Nq>
class RobotModel {
 public:
  virtual ~RobotModel() = default;

  // a = M(q)^-1 (tau - nle(q, v)).
  virtual void forward_dynamics(const VectorQ<Nq>& q, const VectorQ<Nq>& v, const VectorU<Nq>& tau,
                                VectorQ<Nq>& a) const noexcept = 0;
  // a and its partials da/dq, da/dv, da/dtau = M(q)^-1.
  virtual void forward_dynamics_derivatives(const VectorQ<Nq>& q, const VectorQ<Nq>& v, const VectorU<Nq>& tau,
                                            VectorQ<Nq>& a, MatrixQ<Nq>& da_dq, MatrixQ<Nq>& da_dv,
                                            MatrixQ<Nq>& Minv) const noexcept = 0;
  // Inverse dynamics tau = M(q) a + nle(q, v) (the forward dynamics' inverse; the controllers' torque
  // disturbance observer).
  virtual void inverse_dynamics(const VectorQ<Nq>& q, const VectorQ<Nq>& v, const VectorQ<Nq>& a,
                                VectorU<Nq>& tau) const noexcept = 0;
  // The joint-space inertia M(q) (armature included), full symmetric, and the nonlinear effects
  // nle(q, v) = C(q, v) v + g(q) (TSID, the simulated arm).
  virtual void mass_matrix(const VectorQ<Nq>& q, MatrixQ<Nq>& M) const noexcept = 0;
  virtual void nonlinear_effects(const VectorQ<Nq>& q, const VectorQ<Nq>& v, VectorQ<Nq>& nle) const noexcept = 0;
  // Position of the end-effector frame origin in the world.
  virtual void ee_position(const VectorQ<Nq>& q, Vector3& p) const noexcept = 0;
  // Position and the LOCAL_WORLD_ALIGNED frame Jacobian: rows 0-2 = dp/dq (linear velocity of the
  // origin in world axes), rows 3-5 = angular velocity in world axes.
  virtual void ee_jacobian(const VectorQ<Nq>& q, Vector3& p, Matrix6Q<Nq>& J) const noexcept = 0;
  // Position and linear velocity of the frame origin in world axes (value only).
  virtual void ee_linear_velocity(const VectorQ<Nq>& q, const VectorQ<Nq>& v, Vector3& p,
                                  Vector3& vel) const noexcept = 0;
  // Linear velocity J_lin(q) v and its exact partial derivatives.
  virtual void ee_linear_velocity_derivatives(const VectorQ<Nq>& q, const VectorQ<Nq>& v, Vector3& vel,
                                              Matrix3Q<Nq>& dvel_dq, Matrix3Q<Nq>& dvel_dv) const noexcept = 0;
  // Generalised gravity g(q) = rnea(q, 0, 0) and dg/dq.
  virtual void gravity(const VectorQ<Nq>& q, VectorQ<Nq>& g) const noexcept = 0;
  virtual void gravity_derivatives(const VectorQ<Nq>& q, VectorQ<Nq>& g, MatrixQ<Nq>& dg_dq) const noexcept = 0;

  // Everything one shooting node needs at once: the dynamics and the cost terms' robot quantities, written
  // where the caller keeps them. This default composes the four calls above (each with its own kinematic
  // pass); a model with a fused routine overrides it (GeneratedRobot: the generated node_derivatives, one
  // pass). Same results to rounding.
  virtual void node_derivatives(const VectorQ<Nq>& q, const VectorQ<Nq>& v, const VectorU<Nq>& tau, NodeDynamics<Nq>& dyn,
                                NodeKinematics<Nq>& kin) const noexcept {
    forward_dynamics_derivatives(q, v, tau, dyn.a, dyn.da_dq, dyn.da_dv, dyn.Minv);
    ee_jacobian(q, kin.p, kin.J);
    ee_linear_velocity_derivatives(q, v, kin.vel, kin.dvel_dq, kin.dvel_dv);
    gravity_derivatives(q, kin.g, kin.dg_dq);
  }
};

}  // namespace generic

// The 7-joint robot.
using JointLimits = generic::JointLimits<7>;
using NodeKinematics = generic::NodeKinematics<7>;
using NodeDynamics = generic::NodeDynamics<7>;
using RobotModel = generic::RobotModel<7>;

}  // namespace solver
