// Mimic joints that follow a moving joint (codegen/src/emit_mimic.cpp): tests/robots/mimic7 (the iiwa's
// chain, A7 = -0.5 A6 + 0.1: six coordinates, seven bodies) and tests/robots/panda_fingers (the Panda with
// its fingers moving, panda_finger_joint2 = panda_finger_joint1 on another branch of the hand: eight
// coordinates, nine bodies). The model constants, the reduced system against the full tree through an
// explicit G, every derivative against finite differences, the rigid-body identities (M symmetric
// positive definite, aba(rnea(a)) = a, energy balance), the node routine, and no heap allocation.
// (Their values against Pinocchio 3.7's mimic models: the dyncheck_*_pinocchio tests.)
#include <gtest/gtest.h>

#include <mimic7/dynamics.hpp>
#include <panda_fingers/dynamics.hpp>

#include "../support/alloc_counter.hpp"
#include "robot_api.hpp"

namespace {

const auto kMimic7 = DYNCHECK_BIND(mimic7);
const auto kFingers = DYNCHECK_BIND(panda_fingers);

TEST(Mimic7, ModelConstants) {
  EXPECT_EQ(mimic7::kNv, 6);
  EXPECT_EQ(mimic7::kNumBodies, 7);
  EXPECT_EQ(mimic7::full::kNv, 7);
  EXPECT_EQ(mimic7::kJointNames[5], "A6");
  ASSERT_EQ(mimic7::kNumMimics, 1);
  EXPECT_EQ(mimic7::kMimicJointNames[0], "A7");
  EXPECT_EQ(mimic7::kMimicMaster[0], 5);
  EXPECT_EQ(mimic7::kMimicMultiplier[0], -0.5);
  EXPECT_EQ(mimic7::kMimicOffset[0], 0.1);
  for (double a : mimic7::kArmature) EXPECT_EQ(a, 0.1);
  EXPECT_EQ(mimic7::full::kArmature[6], 0.0);  // the mimic has no rotor of its own
}

// The reduced routines equal the full tree's at q_full = G q + offset, projected with G built here.
TEST(Mimic7, ReducedSystemIsTheProjectedFullTree) {
  Eigen::Matrix<double, 7, 6> G = Eigen::Matrix<double, 7, 6>::Zero();
  G.topRows<6>().setIdentity();
  G(6, 5) = -0.5;
  Eigen::Matrix<double, 7, 1> offset = Eigen::Matrix<double, 7, 1>::Zero();
  offset[6] = 0.1;
  for (const auto& s : dyncheck::samples(kMimic7, 8, 31)) {
    const mimic7::full::VectorQ qf = G * s.q + offset, vf = G * s.v, af = G * s.a;
    mimic7::VectorQ tau;
    mimic7::full::VectorQ tau_f;
    mimic7::rnea(s.q, s.v, s.a, tau);
    mimic7::full::rnea(qf, vf, af, tau_f);
    EXPECT_LT(dyncheck::rel_error(tau, G.transpose() * tau_f), 1e-13);
    mimic7::MatrixQ M;
    mimic7::full::MatrixQ Mf;
    mimic7::crba(s.q, M);
    mimic7::full::crba(qf, Mf);
    EXPECT_LT(dyncheck::rel_error(M, G.transpose() * Mf * G), 1e-13);
    mimic7::Placement ee;
    mimic7::full::Placement ee_f;
    mimic7::ee_placement(s.q, ee);
    mimic7::full::ee_placement(qf, ee_f);
    EXPECT_EQ((ee.translation - ee_f.translation).norm(), 0.0);
    mimic7::Matrix6Q J;
    mimic7::full::Matrix6Q Jf;
    mimic7::ee_jacobian(s.q, ee, J);
    mimic7::full::ee_jacobian(qf, ee_f, Jf);
    EXPECT_LT(dyncheck::rel_error(J, Jf * G), 1e-14);
  }
}

TEST(Mimic7, DerivativesMatchFiniteDifferences) { dyncheck::check_derivatives_against_finite_differences(kMimic7, 32); }
TEST(Mimic7, RigidBodyIdentities) { dyncheck::check_identities(kMimic7, 33); }
TEST(Mimic7, NodePassMatchesTheSeparateRoutinesAndFiniteDifferences) { dyncheck::check_node_pass(kMimic7, 34); }

TEST(Mimic7, NoHeapAllocation) {
  const auto s = dyncheck::samples(kMimic7, 1, 35)[0];
  mimic7::NodeData node;
  mimic7::VectorQ ddq;
  mimic7::MatrixQ Minv;
  const std::size_t n = testing_support::allocations_during([&] {
    mimic7::node_derivatives(s.q, s.v, s.tau, node);
    mimic7::aba(s.q, s.v, s.tau, ddq);
    mimic7::minv(s.q, Minv);
  });
  EXPECT_EQ(n, 0u);
}

TEST(PandaFingers, ModelConstants) {
  EXPECT_EQ(panda_fingers::kNv, 8);
  EXPECT_EQ(panda_fingers::kNumBodies, 9);
  EXPECT_EQ(panda_fingers::kJointNames[7], "panda_finger_joint1");
  ASSERT_EQ(panda_fingers::kNumMimics, 1);
  EXPECT_EQ(panda_fingers::kMimicJointNames[0], "panda_finger_joint2");
  EXPECT_EQ(panda_fingers::kMimicMaster[0], 7);
  EXPECT_EQ(panda_fingers::kMimicMultiplier[0], 1.0);
  EXPECT_EQ(panda_fingers::kMimicOffset[0], 0.0);
  // the two fingers hang on the hand (body 6), side by side: a mimic across branches
  EXPECT_EQ(panda_fingers::kParent[7], 6);
  EXPECT_EQ(panda_fingers::kParent[8], 6);
}

// Both fingers open by the one coordinate, symmetrically about the hand's axis (axes +y and -y).
TEST(PandaFingers, FingersOpenTogether) {
  panda_fingers::VectorQ q = panda_fingers::VectorQ::Zero();
  std::array<panda_fingers::Placement, panda_fingers::kNumFrames> closed, open;
  panda_fingers::link_placements(q, closed);
  q[7] = 0.03;
  panda_fingers::link_placements(q, open);
  const auto frame = [](std::string_view name) {
    for (int f = 0; f < panda_fingers::kNumFrames; ++f)
      if (panda_fingers::kFrameNames[static_cast<size_t>(f)] == name) return f;
    return -1;
  };
  const auto moved = [&](std::string_view name) {
    const int f = frame(name);
    return Eigen::Vector3d(open[static_cast<size_t>(f)].translation - closed[static_cast<size_t>(f)].translation);
  };
  const Eigen::Vector3d left = moved("panda_leftfinger"), right = moved("panda_rightfinger");
  EXPECT_NEAR(left.norm(), 0.03, 1e-15);
  EXPECT_NEAR(right.norm(), 0.03, 1e-15);
  EXPECT_LT((left + right).norm(), 1e-15);
}

TEST(PandaFingers, DerivativesMatchFiniteDifferences) { dyncheck::check_derivatives_against_finite_differences(kFingers, 41); }
TEST(PandaFingers, RigidBodyIdentities) { dyncheck::check_identities(kFingers, 42); }
TEST(PandaFingers, NodePassMatchesTheSeparateRoutinesAndFiniteDifferences) { dyncheck::check_node_pass(kFingers, 43); }

}  // namespace
