// RobotModel adapter over the generated iiwa14 dynamics (frame 'contact', armature in M).
#include "solver/iiwa_robot.hpp"

#include <iiwa14/dynamics.hpp>

namespace solver {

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
  void inverse_dynamics(const VectorQ& q, const VectorQ& v, const VectorQ& a, VectorU& tau) const noexcept override {
    iiwa14::rnea(q, v, a, tau);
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
  // One kinematic pass for the whole node (the generated node_derivatives), written in place.
  void node_derivatives(const VectorQ& q, const VectorQ& v, const VectorU& tau, NodeDynamics& dyn,
                        NodeKinematics& kin) const noexcept override {
    iiwa14::Placement ee;
    iiwa14::node_derivatives(q, v, tau,
                             iiwa14::NodeOutputs{dyn.a, dyn.da_dq, dyn.da_dv, dyn.Minv, kin.g, kin.dg_dq, ee, kin.J,
                                                 kin.vel, kin.dvel_dq, kin.dvel_dv});
    kin.p = ee.translation;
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

}  // namespace solver
