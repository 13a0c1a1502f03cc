// The solver's RobotModel on a generated robot: GeneratedRobot<ns::Model> forwards every call to the
// generated routines of namespace `ns` (codegen/, the header's `struct Model`) and is a
// generic::RobotModel<ns::Model::kNq>. One adapter for every generated robot; there is none written per
// robot. A robot whose joint count the solver is not compiled for (solver/types.hpp SOLVER_JOINT_COUNTS),
// or with kNv != kNq, has no adapter: instantiating it fails at compile time with the static_assert below,
// and has_solver_size<M> says so beforehand (robots/registry.hpp lists such a robot without a model and
// refuses it by name).
#pragma once

#include "solver/robot_model.hpp"

namespace solver {

// True if the solver is compiled for the generated robot's joint count (full actuation, kNv = kNq), i.e.
// GeneratedRobot<M> exists.
template <class M>
inline constexpr bool has_solver_size = M::kNq == M::kNv && is_solver_joint_count<M::kNq>;

template <class M>
class GeneratedRobot final : public generic::RobotModel<M::kNq> {
  static_assert(has_solver_size<M>,
                "GeneratedRobot: the solver is not compiled for the robot's joint count (solver/types.hpp "
                "SOLVER_JOINT_COUNTS); it has no RobotModel adapter");
  static constexpr int Nq = M::kNq;
  using VectorQ = generic::VectorQ<Nq>;
  using VectorU = generic::VectorU<Nq>;
  using MatrixQ = generic::MatrixQ<Nq>;
  using Matrix3Q = generic::Matrix3Q<Nq>;
  using Matrix6Q = generic::Matrix6Q<Nq>;
  using NodeDynamics = generic::NodeDynamics<Nq>;
  using NodeKinematics = generic::NodeKinematics<Nq>;

 public:
  void forward_dynamics(const VectorQ& q, const VectorQ& v, const VectorU& tau, VectorQ& a) const noexcept override {
    M::aba(q, v, tau, a);
  }
  void forward_dynamics_derivatives(const VectorQ& q, const VectorQ& v, const VectorU& tau, VectorQ& a,
                                    MatrixQ& da_dq, MatrixQ& da_dv, MatrixQ& Minv) const noexcept override {
    M::aba_derivatives(q, v, tau, a, da_dq, da_dv, Minv);
  }
  void inverse_dynamics(const VectorQ& q, const VectorQ& v, const VectorQ& a, VectorU& tau) const noexcept override {
    M::rnea(q, v, a, tau);
  }
  void mass_matrix(const VectorQ& q, MatrixQ& Mq) const noexcept override { M::crba(q, Mq); }
  void nonlinear_effects(const VectorQ& q, const VectorQ& v, VectorQ& nle) const noexcept override {
    M::nle(q, v, nle);
  }
  void ee_position(const VectorQ& q, Vector3& p) const noexcept override {
    typename M::Placement pl;
    M::ee_placement(q, pl);
    p = pl.translation;
  }
  void ee_jacobian(const VectorQ& q, Vector3& p, Matrix6Q& J) const noexcept override {
    typename M::Placement pl;
    M::ee_jacobian(q, pl, J);
    p = pl.translation;
  }
  void ee_linear_velocity(const VectorQ& q, const VectorQ& v, Vector3& p, Vector3& vel) const noexcept override {
    typename M::Placement pl;
    typename M::Matrix6Q J6;
    M::ee_jacobian(q, pl, J6);
    p = pl.translation;
    vel.noalias() = J6.template topRows<3>() * v;
  }
  void ee_linear_velocity_derivatives(const VectorQ& q, const VectorQ& v, Vector3& vel, Matrix3Q& dvel_dq,
                                      Matrix3Q& dvel_dv) const noexcept override {
    M::ee_velocity_derivatives(q, v, vel, dvel_dq, dvel_dv);
  }
  void gravity(const VectorQ& q, VectorQ& g) const noexcept override { M::gravity(q, g); }
  void gravity_derivatives(const VectorQ& q, VectorQ& g, MatrixQ& dg_dq) const noexcept override {
    M::gravity_derivatives(q, g, dg_dq);
  }
  // One kinematic pass for the whole node (the generated node_derivatives), written in place.
  void node_derivatives(const VectorQ& q, const VectorQ& v, const VectorU& tau, NodeDynamics& dyn,
                        NodeKinematics& kin) const noexcept override {
    typename M::Placement ee;
    M::node_derivatives(q, v, tau,
                        typename M::NodeOutputs{dyn.a, dyn.da_dq, dyn.da_dv, dyn.Minv, kin.g, kin.dg_dq, ee, kin.J,
                                                kin.vel, kin.dvel_dq, kin.dvel_dv});
    kin.p = ee.translation;
  }
};

// The robot's limits from its generated constants, in joint order.
template <class M>
generic::JointLimits<M::kNq> generated_limits() noexcept {
  static_assert(has_solver_size<M>, "generated_limits: the solver is not compiled for the robot's joint count");
  generic::JointLimits<M::kNq> l;
  for (std::size_t i = 0; i < static_cast<std::size_t>(M::kNq); ++i) {
    l.q_lower[i] = M::kLowerPositionLimit[i];
    l.q_upper[i] = M::kUpperPositionLimit[i];
    l.v_max[i] = M::kVelocityLimit[i];
    l.effort[i] = M::kEffortLimit[i];
  }
  return l;
}

}  // namespace solver
