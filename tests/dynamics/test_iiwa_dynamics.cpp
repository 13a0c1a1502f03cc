// The generated iiwa14 dynamics: derivatives against finite differences, rigid-body identities,
// model constants, and no heap allocation in any routine. (The comparison with Pinocchio's
// values is the iiwa-dyncheck test on ../shared/reference.)
#include <gtest/gtest.h>

#include <iiwa14/dynamics.hpp>
#include <vector>

#include "../support/alloc_counter.hpp"
#include "robot_api.hpp"

namespace {

const auto kApi = DYNCHECK_BIND(iiwa14);

TEST(Iiwa14Dynamics, DerivativesMatchFiniteDifferences) { dyncheck::check_derivatives_against_finite_differences(kApi, 1); }

TEST(Iiwa14Dynamics, RigidBodyIdentities) { dyncheck::check_identities(kApi, 2); }

TEST(Iiwa14Dynamics, NodePassMatchesTheSeparateRoutinesAndFiniteDifferences) { dyncheck::check_node_pass(kApi, 3); }

TEST(Iiwa14Dynamics, ModelConstantsFromUrdfAndConfig) {
  EXPECT_EQ(iiwa14::kNq, 7);
  EXPECT_EQ(iiwa14::kJointNames[0], "A1");
  EXPECT_EQ(iiwa14::kJointNames[6], "A7");
  EXPECT_EQ(iiwa14::kEeFrameName, "contact");
  EXPECT_DOUBLE_EQ(iiwa14::kUpperPositionLimit[6], 3.05433);
  EXPECT_DOUBLE_EQ(iiwa14::kVelocityLimit[3], 1.309);
  EXPECT_DOUBLE_EQ(iiwa14::kEffortLimit[0], 320.0);
  for (double a : iiwa14::kArmature) EXPECT_DOUBLE_EQ(a, 0.1);
  EXPECT_DOUBLE_EQ(iiwa14::kGravity[2], -9.81);
  // SOURCE.md: at q = 0 the contact frame sits at (0, 0, 1.301) m.
  iiwa14::Placement p;
  iiwa14::ee_placement(iiwa14::VectorQ::Zero(), p);
  EXPECT_NEAR(p.translation.x(), 0.0, 1e-6);
  EXPECT_NEAR(p.translation.y(), 0.0, 1e-6);
  EXPECT_NEAR(p.translation.z(), 1.301, 1e-6);
  // The armature is on the diagonal of M: the last joint's inertia is dominated by it.
  iiwa14::MatrixQ M;
  iiwa14::crba(iiwa14::VectorQ::Zero(), M);
  EXPECT_GT(M(6, 6), 0.1);
  EXPECT_LT(M(6, 6), 0.11);
}

TEST(Iiwa14Dynamics, LinkPlacementsIncludeEveryUrdfLink) {
  std::array<iiwa14::Placement, iiwa14::kNumFrames> all;
  const iiwa14::VectorQ q = iiwa14::VectorQ::LinSpaced(0.1, 0.7);
  iiwa14::link_placements(q, all);
  iiwa14::Placement ee;
  iiwa14::ee_placement(q, ee);
  EXPECT_EQ(iiwa14::kFrameNames[iiwa14::kEeFrame], "contact");
  EXPECT_LT((all[iiwa14::kEeFrame].translation - ee.translation).norm(), 1e-15);
  EXPECT_LT((all[iiwa14::kEeFrame].rotation - ee.rotation).norm(), 1e-15);
  // world and iiwa_base are fixed, L7 -> contact is 0.04 m along L7's z.
  EXPECT_EQ(all[0].translation.norm(), 0.0);
  const int l7 = iiwa14::kEeFrame - 1;
  EXPECT_EQ(iiwa14::kFrameNames[static_cast<size_t>(l7)], "L7");
  EXPECT_NEAR((all[iiwa14::kEeFrame].translation - all[static_cast<size_t>(l7)].translation).norm(), 0.04, 1e-15);
  for (const auto& p : all) EXPECT_LT((p.rotation * p.rotation.transpose() - Eigen::Matrix3d::Identity()).norm(), 1e-14);
}

TEST(Iiwa14Dynamics, NoRoutineAllocates) {
  using namespace iiwa14;
  const VectorQ q = VectorQ::LinSpaced(-0.5, 0.9), v = VectorQ::Constant(0.3), a = VectorQ::Constant(-1.0);
  Placement p;
  std::array<Placement, kNumFrames> all;
  Matrix6Q J;
  Matrix3Q d1, d2;
  Eigen::Vector3d vel;
  VectorQ out;
  MatrixQ m1, m2, m3;
  NodeData node;
  const std::size_t n = testing_support::allocations_during([&] {
    for (int k = 0; k < 10; ++k) {
      ee_placement(q, p);
      link_placements(q, all);
      ee_jacobian(q, p, J);
      ee_velocity_derivatives(q, v, vel, d1, d2);
      rnea(q, v, a, out);
      nle(q, v, out);
      gravity(q, out);
      crba(q, m1);
      minv(q, m1);
      aba(q, v, a, out);
      rnea_derivatives(q, v, a, m1, m2);
      gravity_derivatives(q, out, m1);
      aba_derivatives(q, v, a, out, m1, m2, m3);
      node_derivatives(q, v, a, node);
    }
  });
  EXPECT_EQ(n, 0u);
  // The counter itself works.
  volatile std::size_t size = 3;
  EXPECT_GE(testing_support::allocations_during([&] { std::vector<int> x(size); x[0] = 1; EXPECT_EQ(x[0], 1); }), 1u);
}

}  // namespace
