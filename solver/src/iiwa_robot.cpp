// RobotModel adapter over the generated iiwa14 dynamics (frame 'contact', armature in M).
#include "iiwa_solver/iiwa_robot.hpp"

#include <iiwa14/dynamics.hpp>

namespace iiwa_solver {

namespace {

static_assert(iiwa14::kNq == kNq && iiwa14::kNv == kNv, "generated robot has an unexpected size");

class Iiwa14Robot final : public RobotModel {
 public:
  void forward_dynamics(const VectorQ& q, const VectorQ& v, const VectorU& tau, VectorQ& a) const noexcept override {
    iiwa14::aba(q, v, tau, a);
  }
  void forward_dynamics_derivatives(const VectorQ& q, const VectorQ& v, const VectorU& tau, VectorQ& a,
                                    MatrixQ& da_dq, MatrixQ& da_dv, MatrixQ& Minv) const noexcept override {
    iiwa14::aba_derivatives(q, v, tau, a, da_dq, da_dv, Minv);
  }
  void ee_position(const VectorQ& q, Vector3& p) const noexcept override {
    iiwa14::Placement M;
    iiwa14::ee_placement(q, M);
    p = M.translation;
  }
  void ee_jacobian(const VectorQ& q, Vector3& p, Matrix6Q& J) const noexcept override {
    iiwa14::Placement M;
    iiwa14::ee_jacobian(q, M, J);
    p = M.translation;
  }
  void ee_linear_velocity(const VectorQ& q, const VectorQ& v, Vector3& p, Vector3& vel) const noexcept override {
    iiwa14::Placement M;
    iiwa14::Matrix6Q J6;
    iiwa14::ee_jacobian(q, M, J6);
    p = M.translation;
    vel.noalias() = J6.topRows<3>() * v;
  }
  void ee_linear_velocity_derivatives(const VectorQ& q, const VectorQ& v, Vector3& vel, Matrix3Q& dvel_dq,
                                      Matrix3Q& dvel_dv) const noexcept override {
    iiwa14::ee_velocity_derivatives(q, v, vel, dvel_dq, dvel_dv);
  }
  void gravity(const VectorQ& q, VectorQ& g) const noexcept override { iiwa14::gravity(q, g); }
  void gravity_derivatives(const VectorQ& q, VectorQ& g, MatrixQ& dg_dq) const noexcept override {
    iiwa14::gravity_derivatives(q, g, dg_dq);
  }
  // One kinematic pass for the whole node (the generated node_derivatives).
  void node_derivatives(const VectorQ& q, const VectorQ& v, const VectorU& tau, NodeDerivatives& out) const noexcept override {
    iiwa14::NodeData d;
    iiwa14::node_derivatives(q, v, tau, d);
    out.a = d.ddq;
    out.da_dq = d.dddq_dq;
    out.da_dv = d.dddq_dv;
    out.Minv = d.Minv;
    out.kin.p = d.ee.translation;
    out.kin.J = d.ee_jacobian;
    out.kin.vel = d.ee_linear_velocity;
    out.kin.dvel_dq = d.ee_dvel_dq;
    out.kin.dvel_dv = d.ee_dvel_dv;
    out.kin.g = d.g;
    out.kin.dg_dq = d.dg_dq;
  }
};

const Iiwa14Robot kRobot;

Iiwa14Limits make_limits() noexcept {
  Iiwa14Limits l;
  for (std::size_t i = 0; i < static_cast<std::size_t>(kNq); ++i) {
    l.q_lower[i] = iiwa14::kLowerPositionLimit[i];
    l.q_upper[i] = iiwa14::kUpperPositionLimit[i];
    l.v_max[i] = iiwa14::kVelocityLimit[i];
    l.effort[i] = iiwa14::kEffortLimit[i];
  }
  return l;
}
const Iiwa14Limits kLimits = make_limits();

}  // namespace

const RobotModel& iiwa14_robot() noexcept { return kRobot; }
const Iiwa14Limits& iiwa14_limits() noexcept { return kLimits; }

void iiwa14_state_limits(VectorX& lower, VectorX& upper) noexcept { kLimits.state_box(lower, upper); }

}  // namespace iiwa_solver
