// The generator on a nine-joint tree (tests/robots/tree9: a torso with two arms): the generated code holds
// the bodies in three SIMD packs of four, one a chain, one whose bodies hang on two branches, one with the
// last body alone, with children in other packs. Every derivative against finite differences, the
// rigid-body identities, the fused node routine against the separate ones, and the tree's sparsity.
#include <gtest/gtest.h>

#include <tree9/dynamics.hpp>

#include "robot_api.hpp"

namespace {

const auto kApi = DYNCHECK_BIND(tree9);

TEST(Tree9Generated, StructureFromTheUrdf) {
  EXPECT_EQ(tree9::kNv, 9);
  const std::array<int, 9> parent = {-1, 0, 1, 2, 3, 0, 5, 6, 7};
  for (int i = 0; i < 9; ++i) EXPECT_EQ(tree9::kParent[static_cast<size_t>(i)], parent[static_cast<size_t>(i)]) << i;
  EXPECT_EQ(tree9::kEeFrameName, "l_tip");
}

TEST(Tree9Generated, DerivativesMatchFiniteDifferences) { dyncheck::check_derivatives_against_finite_differences(kApi, 21); }

TEST(Tree9Generated, RigidBodyIdentities) { dyncheck::check_identities(kApi, 22); }

TEST(Tree9Generated, NodePassMatchesTheSeparateRoutinesAndFiniteDifferences) { dyncheck::check_node_pass(kApi, 23); }

TEST(Tree9Generated, TheArmsDoNotCouple) {
  // Joints 1-4 (left arm) and 5-8 (right arm) share no body: exact zeros in M, the derivatives, dg/dq;
  // the right arm does not move the left tip.
  for (const auto& s : dyncheck::samples(kApi, 4, 24)) {
    tree9::MatrixQ M, dq, dv;
    tree9::crba(s.q, M);
    tree9::rnea_derivatives(s.q, s.v, s.a, dq, dv);
    tree9::NodeData node;
    tree9::node_derivatives(s.q, s.v, s.tau, node);
    for (int l = 1; l <= 4; ++l) {
      for (int r = 5; r <= 8; ++r) {
        EXPECT_EQ(M(l, r), 0.0);
        EXPECT_EQ(dq(l, r), 0.0);
        EXPECT_EQ(dq(r, l), 0.0);
        EXPECT_EQ(dv(l, r), 0.0);
        EXPECT_EQ(node.dg_dq(l, r), 0.0);
        EXPECT_EQ(node.dg_dq(r, l), 0.0);
      }
    }
    for (int r = 5; r <= 8; ++r) {
      EXPECT_EQ(node.ee_jacobian.col(r).norm(), 0.0);
      EXPECT_EQ(node.ee_dvel_dq.col(r).norm(), 0.0);
    }
    // d ddq / dq couples the arms through M^-1 (the torso): not zero.
    EXPECT_NE(node.dddq_dq(1, 6), 0.0);
  }
}

}  // namespace
