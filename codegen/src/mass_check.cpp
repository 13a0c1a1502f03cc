// The generated dynamics divide by the pivots of M's factorisation: a joint that moves no inertia (a
// chain of massless links, a point mass on its axis) with no armature makes M singular, and aba / minv
// would return inf or NaN. Checked at generation time on M(0)'s diagonal from the composite inertias.
#include <Eigen/Core>
#include <sstream>
#include <vector>

#include "error.hpp"
#include "kinematic_tree.hpp"

namespace codegen {
namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return s;
}

// Spatial inertia [angular; linear] about the body-frame origin, in body axes.
Matrix6 spatial_inertia(const Body& b) {
  Matrix6 I = Matrix6::Zero();
  I.topLeftCorner<3, 3>() = b.I;
  I.topRightCorner<3, 3>() = skew(b.h);
  I.bottomLeftCorner<3, 3>() = skew(b.h).transpose();
  I.bottomRightCorner<3, 3>() = b.mass * Eigen::Matrix3d::Identity();
  return I;
}

// The force transform of a child frame with pose (R, p) in its parent: child coordinates -> parent.
Matrix6 force_to_parent(const Body& b) {
  Matrix6 X = Matrix6::Zero();
  X.topLeftCorner<3, 3>() = b.R;
  X.topRightCorner<3, 3>() = skew(b.p) * b.R;
  X.bottomRightCorner<3, 3>() = b.R;
  return X;
}

}  // namespace

void check_mass_matrix(const KinematicTree& tree, const std::string& urdf_name) {
  const int n = tree.size();
  std::vector<Matrix6> Ic(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) Ic[static_cast<size_t>(i)] = spatial_inertia(tree.bodies[static_cast<size_t>(i)]);
  for (int i = n - 1; i >= 0; --i) {
    const Body& b = tree.bodies[static_cast<size_t>(i)];
    if (b.parent >= 0) {
      const Matrix6 X = force_to_parent(b);
      Ic[static_cast<size_t>(b.parent)] += X * Ic[static_cast<size_t>(i)] * X.transpose();
    }
  }
  for (int i = 0; i < n; ++i) {
    const Body& b = tree.bodies[static_cast<size_t>(i)];
    if (b.mimic_master >= 0) continue;  // it moves with its master, whose diagonal includes it
    const int k = b.type == JointType::Revolute ? 2 : 5;  // the joint's motion is along body z
    const double Mii = Ic[static_cast<size_t>(i)](k, k) + b.armature;
    if (Mii > 1e-12) continue;
    std::ostringstream s;
    s << urdf_name << ": joint '" << b.joint_name << "' moves no inertia about its axis (link '" << b.link_name
      << "' and everything below it: M(0)[" << i << "][" << i << "] = " << Mii
      << "), so the mass matrix is singular: give a link it moves an <inertial>, give the joint an armature in "
         "robot.yaml, or lock it under locked_joints";
    throw Error(s.str());
  }
}

}  // namespace codegen
