// The generated RobotModel adapter (solver/generated_robot.hpp): every output is bit for bit the generated
// routine's (what the hand-written iiwa adapter computed), on the iiwa 14 (solver::iiwa14_robot()), the
// Panda (7 joints) and the UR5 (6 joints, a generic::RobotModel<6>), over many states within the joint
// limits; a robot of a joint count the solver is not compiled for has no adapter.
#include <gtest/gtest.h>

#include <cstring>
#include <iiwa14/dynamics.hpp>
#include <panda/dynamics.hpp>
#include <random>
#include <tuple>
#include <type_traits>
#include <ur5/dynamics.hpp>

#include "solver/generated_robot.hpp"
#include "solver/iiwa_robot.hpp"

using namespace solver;

namespace {

template <class A, class B>
bool same_bits(const A& a, const B& b) {
  static_assert(sizeof(a) == sizeof(b));
  return std::memcmp(a.data(), b.data(), sizeof(typename A::Scalar) * static_cast<std::size_t>(a.size())) == 0;
}

// The solver's types for robot M's joint count.
template <class M>
struct Types {
  using VectorQ = generic::VectorQ<M::kNq>;
  using MatrixQ = generic::MatrixQ<M::kNq>;
  using Matrix3Q = generic::Matrix3Q<M::kNq>;
  using Matrix6Q = generic::Matrix6Q<M::kNq>;
  using RobotModel = generic::RobotModel<M::kNq>;
  using NodeDynamics = generic::NodeDynamics<M::kNq>;
  using NodeKinematics = generic::NodeKinematics<M::kNq>;
};

template <class M>
struct State {
  typename Types<M>::VectorQ q, v, tau, a;
};

template <class M>
State<M> random_state(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0), s(-1.0, 1.0);
  State<M> x;
  for (int i = 0; i < M::kNq; ++i) {
    const auto j = static_cast<std::size_t>(i);
    x.q(i) = M::kLowerPositionLimit[j] + u(rng) * (M::kUpperPositionLimit[j] - M::kLowerPositionLimit[j]);
    x.v(i) = s(rng) * M::kVelocityLimit[j];
    x.tau(i) = s(rng) * M::kEffortLimit[j];
    x.a(i) = 5.0 * s(rng);
  }
  return x;
}

// Dynamics calls: the adapter's outputs against the generated routines called directly.
template <class M>
void expect_dynamics(const typename Types<M>::RobotModel& r, const State<M>& x) {
  using VectorQ = typename Types<M>::VectorQ;
  using MatrixQ = typename Types<M>::MatrixQ;
  VectorQ a, a0, tau, tau0, g, g0;
  MatrixQ dq, dv, Mi, dq0, dv0, Mi0, dg, dg0;
  r.forward_dynamics(x.q, x.v, x.tau, a);
  M::aba(x.q, x.v, x.tau, a0);
  EXPECT_TRUE(same_bits(a, a0));
  r.forward_dynamics_derivatives(x.q, x.v, x.tau, a, dq, dv, Mi);
  M::aba_derivatives(x.q, x.v, x.tau, a0, dq0, dv0, Mi0);
  EXPECT_TRUE(same_bits(a, a0) && same_bits(dq, dq0) && same_bits(dv, dv0) && same_bits(Mi, Mi0));
  r.inverse_dynamics(x.q, x.v, x.a, tau);
  M::rnea(x.q, x.v, x.a, tau0);
  EXPECT_TRUE(same_bits(tau, tau0));
  r.gravity(x.q, g);
  M::gravity(x.q, g0);
  EXPECT_TRUE(same_bits(g, g0));
  MatrixQ Mq, Mq0;
  r.mass_matrix(x.q, Mq);
  M::crba(x.q, Mq0);
  EXPECT_TRUE(same_bits(Mq, Mq0));
  r.nonlinear_effects(x.q, x.v, tau);
  M::nle(x.q, x.v, tau0);
  EXPECT_TRUE(same_bits(tau, tau0));
  r.gravity_derivatives(x.q, g, dg);
  M::gravity_derivatives(x.q, g0, dg0);
  EXPECT_TRUE(same_bits(g, g0) && same_bits(dg, dg0));
}

// End-effector calls and the fused node.
template <class M>
void expect_kinematics(const typename Types<M>::RobotModel& r, const State<M>& x) {
  using Matrix6Q = typename Types<M>::Matrix6Q;
  using Matrix3Q = typename Types<M>::Matrix3Q;
  typename M::Placement pl;
  typename M::Matrix6Q J0;
  Vector3 p, vel, vel0;
  Matrix6Q J;
  Matrix3Q dq, dv, dq0, dv0;
  r.ee_position(x.q, p);
  M::ee_placement(x.q, pl);
  EXPECT_TRUE(same_bits(p, pl.translation));
  r.ee_jacobian(x.q, p, J);
  M::ee_jacobian(x.q, pl, J0);
  EXPECT_TRUE(same_bits(p, pl.translation) && same_bits(J, J0));
  r.ee_linear_velocity(x.q, x.v, p, vel);
  vel0.noalias() = J0.template topRows<3>() * x.v;
  EXPECT_TRUE(same_bits(p, pl.translation) && same_bits(vel, vel0));
  r.ee_linear_velocity_derivatives(x.q, x.v, vel, dq, dv);
  M::ee_velocity_derivatives(x.q, x.v, vel0, dq0, dv0);
  EXPECT_TRUE(same_bits(vel, vel0) && same_bits(dq, dq0) && same_bits(dv, dv0));
  typename Types<M>::NodeDynamics dyn;
  typename Types<M>::NodeKinematics kin;
  r.node_derivatives(x.q, x.v, x.tau, dyn, kin);
  typename M::NodeData nd;
  typename Types<M>::VectorQ tau = x.tau;
  M::node_derivatives(x.q, x.v, tau,
                      typename M::NodeOutputs{nd.ddq, nd.dddq_dq, nd.dddq_dv, nd.Minv, nd.g, nd.dg_dq, nd.ee,
                                              nd.ee_jacobian, nd.ee_linear_velocity, nd.ee_dvel_dq, nd.ee_dvel_dv});
  EXPECT_TRUE(same_bits(dyn.a, nd.ddq) && same_bits(dyn.da_dq, nd.dddq_dq) && same_bits(dyn.da_dv, nd.dddq_dv) &&
              same_bits(dyn.Minv, nd.Minv));
  EXPECT_TRUE(same_bits(kin.g, nd.g) && same_bits(kin.dg_dq, nd.dg_dq) && same_bits(kin.p, nd.ee.translation) &&
              same_bits(kin.J, nd.ee_jacobian) && same_bits(kin.vel, nd.ee_linear_velocity) &&
              same_bits(kin.dvel_dq, nd.ee_dvel_dq) && same_bits(kin.dvel_dv, nd.ee_dvel_dv));
}

template <class M>
void expect_adapter(const typename Types<M>::RobotModel& r, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  for (int k = 0; k < 2000; ++k) {
    const State<M> x = random_state<M>(rng);
    expect_dynamics<M>(r, x);
    expect_kinematics<M>(r, x);
    if (::testing::Test::HasFailure()) {
      ADD_FAILURE() << M::kName << ": first difference at state " << k;
      return;
    }
  }
}

}  // namespace

TEST(GeneratedRobot, IiwaAdapterIsTheGeneratedRoutinesBitForBit) { expect_adapter<iiwa14::Model>(iiwa14_robot(), 1); }

TEST(GeneratedRobot, PandaAdapterIsTheGeneratedRoutinesBitForBit) {
  const GeneratedRobot<panda::Model> panda_robot;
  expect_adapter<panda::Model>(panda_robot, 2);
}

TEST(GeneratedRobot, Ur5AdapterIsTheGeneratedRoutinesBitForBit) {
  const GeneratedRobot<ur5::Model> ur5_robot;
  static_assert(std::is_base_of_v<generic::RobotModel<6>, GeneratedRobot<ur5::Model>>);
  expect_adapter<ur5::Model>(ur5_robot, 3);
}

TEST(GeneratedRobot, LimitsAreTheGeneratedConstants) {
  const JointLimits& l = iiwa14_limits();
  for (std::size_t i = 0; i < static_cast<std::size_t>(kNq); ++i) {
    EXPECT_EQ(l.q_lower[i], iiwa14::kLowerPositionLimit[i]);
    EXPECT_EQ(l.q_upper[i], iiwa14::kUpperPositionLimit[i]);
    EXPECT_EQ(l.v_max[i], iiwa14::kVelocityLimit[i]);
    EXPECT_EQ(l.effort[i], iiwa14::kEffortLimit[i]);
  }
  const JointLimits p = generated_limits<panda::Model>();
  EXPECT_EQ(p.effort[0], panda::kEffortLimit[0]);
  EXPECT_EQ(p.v_max[6], panda::kVelocityLimit[6]);
  const generic::JointLimits<6> u = generated_limits<ur5::Model>();
  for (std::size_t i = 0; i < 6; ++i) {
    EXPECT_EQ(u.q_lower[i], ur5::kLowerPositionLimit[i]);
    EXPECT_EQ(u.q_upper[i], ur5::kUpperPositionLimit[i]);
    EXPECT_EQ(u.v_max[i], ur5::kVelocityLimit[i]);
    EXPECT_EQ(u.effort[i], ur5::kEffortLimit[i]);
  }
}

namespace {
// Stand-ins for generated models the solver has no instantiation for.
struct NineJoints {
  static constexpr int kNq = 9, kNv = 9;
};
struct Underactuated {  // kNv != kNq
  static constexpr int kNq = 7, kNv = 6;
};
}  // namespace

TEST(GeneratedRobot, OnlyRobotsOfTheSolverJointCountsHaveAnAdapter) {
  static_assert(has_solver_size<iiwa14::Model> && has_solver_size<panda::Model> && has_solver_size<ur5::Model>);
  static_assert(!has_solver_size<NineJoints> && !has_solver_size<Underactuated>);
  static_assert(is_solver_joint_count<6> && is_solver_joint_count<7> && !is_solver_joint_count<8>);
  static_assert(std::is_same_v<PerJointCount<generic::RobotModel>,
                               std::tuple<generic::RobotModel<6>, generic::RobotModel<7>>>);
  EXPECT_EQ(ur5::Model::kNq, 6);
}
