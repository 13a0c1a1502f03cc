// The generator on a second, different URDF (tests/robots/testarm: a tree with prismatic,
// continuous, skew-axis, -z and fixed joints). The generated code is checked against an
// independent reference built here from the same URDF with urdfdom alone:
//   - link placements against a plain forward-kinematics composition of the URDF transforms;
//   - M against the kinetic energy of the URDF inertials: sum m Jc^T Jc + Jw^T I Jw + armature,
//     with the link Jacobians taken by finite differences of that forward kinematics;
//   - g against the gradient of the potential energy -sum m g.c;
//   - nle - g against the Lagrangian Coriolis term M'(q; v) v - 1/2 d/dq (v^T M v);
// then every derivative against finite differences and the rigid-body identities.
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Geometry>
#include <map>
#include <testarm/dynamics.hpp>

#include "robot_api.hpp"

namespace {

using testarm::kNv;
using VQ = testarm::VectorQ;
using MQ = testarm::MatrixQ;

const auto kApi = DYNCHECK_BIND(testarm);
const Eigen::Vector3d kGravity(0.5, -0.3, -9.6);                // robot.yaml
const std::array<double, kNv> kArmature = {0.01, 0.2, 0.0, 0.05};  // robot.yaml

Eigen::Isometry3d pose(const urdf::Pose& p) {
  double x, y, z, w;
  p.rotation.getQuaternion(x, y, z, w);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(w, x, y, z).toRotationMatrix();
  T.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return T;
}

class Reference {
 public:
  Reference() {
    model_ = urdf::parseURDFFile(TESTARM_URDF);
    if (!model_) throw std::runtime_error("cannot parse " TESTARM_URDF);
    for (int i = 0; i < kNv; ++i) index_[std::string(testarm::kJointNames[static_cast<size_t>(i)])] = i;
  }

  // World pose of every link, by composing origin * motion(q) down the URDF tree.
  std::map<std::string, Eigen::Isometry3d> fk(const VQ& q) const {
    std::map<std::string, Eigen::Isometry3d> out;
    walk(model_->getRoot(), Eigen::Isometry3d::Identity(), q, out);
    return out;
  }

  struct LinkInertia {
    std::string link;
    double m;
    Eigen::Isometry3d origin;
    Eigen::Matrix3d I;
  };
  std::vector<LinkInertia> inertias() const {
    std::vector<LinkInertia> v;
    for (const auto& [name, link] : model_->links_) {
      if (!link->inertial || !link->parent_joint) continue;
      const auto& in = *link->inertial;
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      v.push_back({name, in.mass, pose(in.origin), I});
    }
    return v;
  }

  MQ mass_matrix(const VQ& q) const {
    MQ M = MQ::Zero();
    const double h = 1e-6;
    for (const auto& li : inertias()) {
      Eigen::Matrix<double, 3, kNv> Jc, Jw;
      const Eigen::Isometry3d T0 = fk(q).at(li.link) * li.origin;
      for (int j = 0; j < kNv; ++j) {
        VQ qp = q, qm = q;
        qp[j] += h;
        qm[j] -= h;
        const Eigen::Isometry3d Tp = fk(qp).at(li.link) * li.origin, Tm = fk(qm).at(li.link) * li.origin;
        Jc.col(j) = (Tp.translation() - Tm.translation()) / (2 * h);
        Jw.col(j) = dyncheck::vee((Tp.linear() - Tm.linear()) / (2 * h) * T0.linear().transpose());
      }
      const Eigen::Matrix3d Iw = T0.linear() * li.I * T0.linear().transpose();
      M += li.m * Jc.transpose() * Jc + Jw.transpose() * Iw * Jw;
    }
    for (int i = 0; i < kNv; ++i) M(i, i) += kArmature[static_cast<size_t>(i)];
    return M;
  }

  double potential(const VQ& q) const {
    double U = 0.0;
    const auto poses = fk(q);
    for (const auto& li : inertias()) U -= li.m * kGravity.dot((poses.at(li.link) * li.origin).translation());
    return U;
  }

 private:
  void walk(const urdf::LinkConstSharedPtr& link, const Eigen::Isometry3d& T, const VQ& q,
            std::map<std::string, Eigen::Isometry3d>& out) const {
    out[link->name] = T;
    for (const auto& j : link->child_joints) {
      Eigen::Isometry3d Tj = T * pose(j->parent_to_joint_origin_transform);
      const Eigen::Vector3d axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized();
      if (j->type == urdf::Joint::REVOLUTE || j->type == urdf::Joint::CONTINUOUS) {
        Tj.rotate(Eigen::AngleAxisd(q[index_.at(j->name)], axis));
      } else if (j->type == urdf::Joint::PRISMATIC) {
        Tj.translate(q[index_.at(j->name)] * axis);
      }
      walk(model_->getLink(j->child_link_name), Tj, q, out);
    }
  }

  urdf::ModelInterfaceSharedPtr model_;
  std::map<std::string, int> index_;
};

TEST(TestArmGenerated, StructureFromTheUrdf) {
  EXPECT_EQ(kNv, 4);
  EXPECT_EQ(testarm::kJointNames[0], "j1_yaw");
  EXPECT_EQ(testarm::kJointNames[1], "j2_slide");
  EXPECT_EQ(testarm::kJointNames[2], "j3_tilt");
  EXPECT_EQ(testarm::kJointNames[3], "j4_side");
  EXPECT_EQ(testarm::kParent[0], -1);
  EXPECT_EQ(testarm::kParent[1], 0);
  EXPECT_EQ(testarm::kParent[2], 1);
  EXPECT_EQ(testarm::kParent[3], 0);  // the branch
  EXPECT_EQ(testarm::kNumFrames, 8);   // every URDF link is a frame
  EXPECT_EQ(testarm::kEeFrameName, "tip");
  EXPECT_TRUE(std::isinf(testarm::kUpperPositionLimit[2]));  // continuous
  EXPECT_DOUBLE_EQ(testarm::kUpperPositionLimit[1], 0.4);
  for (int i = 0; i < kNv; ++i) EXPECT_DOUBLE_EQ(testarm::kArmature[static_cast<size_t>(i)], kArmature[static_cast<size_t>(i)]);
  EXPECT_DOUBLE_EQ(testarm::kGravity[0], 0.5);
  EXPECT_EQ(static_cast<int>(testarm::Joint::j4_side), 3);
}

TEST(TestArmGenerated, PlacementsMatchIndependentForwardKinematics) {
  const Reference ref;
  for (const auto& s : dyncheck::samples(kApi, 10, 7)) {
    std::array<testarm::Placement, testarm::kNumFrames> all;
    testarm::link_placements(s.q, all);
    const auto expected = ref.fk(s.q);
    for (int f = 0; f < testarm::kNumFrames; ++f) {
      const Eigen::Isometry3d& T = expected.at(std::string(testarm::kFrameNames[static_cast<size_t>(f)]));
      EXPECT_LT((all[static_cast<size_t>(f)].translation - T.translation()).norm(), 1e-13) << testarm::kFrameNames[static_cast<size_t>(f)];
      EXPECT_LT((all[static_cast<size_t>(f)].rotation - T.linear()).norm(), 1e-13) << testarm::kFrameNames[static_cast<size_t>(f)];
    }
    testarm::Placement ee;
    testarm::ee_placement(s.q, ee);
    EXPECT_LT((ee.translation - expected.at("tip").translation()).norm(), 1e-13);
  }
}

TEST(TestArmGenerated, MassMatrixMatchesKineticEnergyOfUrdfInertials) {
  const Reference ref;
  for (const auto& s : dyncheck::samples(kApi, 6, 8)) {
    MQ M;
    testarm::crba(s.q, M);
    EXPECT_LT(dyncheck::rel_error(M, ref.mass_matrix(s.q)), 1e-8);
  }
}

TEST(TestArmGenerated, GravityIsThePotentialGradient) {
  const Reference ref;
  for (const auto& s : dyncheck::samples(kApi, 6, 9)) {
    VQ g;
    testarm::gravity(s.q, g);
    const auto U = [&](const VQ& q) { return Eigen::Matrix<double, 1, 1>(ref.potential(q)); };
    const Eigen::MatrixXd dU = dyncheck::central_difference<kNv>(U, s.q);
    EXPECT_LT(dyncheck::rel_error(g, dU.transpose()), 1e-7);
  }
}

TEST(TestArmGenerated, CoriolisMatchesLagrangian) {
  for (const auto& s : dyncheck::samples(kApi, 6, 10)) {
    VQ n, g;
    testarm::nle(s.q, s.v, n);
    testarm::gravity(s.q, g);
    const double h = 1e-6;
    MQ Mp, Mm;
    testarm::crba(s.q + h * s.v, Mp);
    testarm::crba(s.q - h * s.v, Mm);
    const VQ Mdot_v = (Mp - Mm) / (2 * h) * s.v;
    const auto kin = [&](const VQ& q) {
      MQ M;
      testarm::crba(q, M);
      return Eigen::Matrix<double, 1, 1>(0.5 * s.v.dot(M * s.v));
    };
    const VQ dT = dyncheck::central_difference<kNv>(kin, s.q).transpose();
    EXPECT_LT(dyncheck::rel_error(n - g, Mdot_v - dT), 1e-7);
  }
}

TEST(TestArmGenerated, DerivativesMatchFiniteDifferences) { dyncheck::check_derivatives_against_finite_differences(kApi, 11); }

TEST(TestArmGenerated, RigidBodyIdentities) { dyncheck::check_identities(kApi, 12); }

TEST(TestArmGenerated, NodePassMatchesTheSeparateRoutinesAndFiniteDifferences) { dyncheck::check_node_pass(kApi, 14); }

TEST(TestArmGenerated, UnrelatedBranchesDoNotCouple) {
  // j3 (on the slide branch) and j4 (the side branch) share no body: M and the derivatives are 0 there.
  for (const auto& s : dyncheck::samples(kApi, 4, 13)) {
    MQ M, dq, dv;
    testarm::crba(s.q, M);
    EXPECT_EQ(M(2, 3), 0.0);
    EXPECT_EQ(M(1, 3), 0.0);
    testarm::rnea_derivatives(s.q, s.v, s.a, dq, dv);
    EXPECT_EQ(dq(2, 3), 0.0);
    EXPECT_EQ(dv(3, 1), 0.0);
    testarm::NodeData node;
    testarm::node_derivatives(s.q, s.v, s.tau, node);
    EXPECT_EQ(node.dg_dq(2, 3), 0.0);
    EXPECT_EQ(node.dg_dq(3, 1), 0.0);
    EXPECT_EQ(node.ee_jacobian.col(3).norm(), 0.0);  // the side branch does not move the tip
    EXPECT_EQ(node.ee_dvel_dq.col(3).norm(), 0.0);
  }
}

}  // namespace
