// The generated dynamics divide by the pivots of M's factorisation: a joint that moves no inertia (a
// chain of massless links, a point mass on its axis) with no armature makes M singular, and aba / minv
// would return inf or NaN. Checked at generation time on M(0)'s diagonal from the composite inertias (with
// mimic joints, the reduced M's: a coordinate's joint and the mimics that follow it, each scaled).
#include <Eigen/Core>
#include <sstream>
#include <utility>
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

// M(0)[i][j] from the composite inertias (body frames): s_i . (X_{i<-j} Ic_j s_j) for i supporting j, 0 for
// unrelated branches; s is the joint's motion along body z.
double mass_entry(const KinematicTree& tree, const std::vector<Matrix6>& Ic, int i, int j) {
  if (tree.supports(j, i)) std::swap(i, j);
  if (!tree.supports(i, j)) return 0.0;
  const auto axis = [&](int b) {
    Eigen::Matrix<double, 6, 1> s = Eigen::Matrix<double, 6, 1>::Zero();
    s[tree.bodies[static_cast<size_t>(b)].type == JointType::Revolute ? 2 : 5] = 1.0;
    return s;
  };
  Eigen::Matrix<double, 6, 1> f = Ic[static_cast<size_t>(j)] * axis(j);
  for (int k = j; k != i; k = tree.parent(k)) f = force_to_parent(tree.bodies[static_cast<size_t>(k)]) * f;
  return axis(i).dot(f);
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
  // Each coordinate's diagonal entry of the (reduced) M: its joint and the mimics that follow it, each scaled.
  for (int c = 0, i = 0; i < n; ++i) {
    const Body& b = tree.bodies[static_cast<size_t>(i)];
    if (b.mimic_master >= 0) continue;
    const auto scale = [&](int k) { return tree.is_mimic(k) ? tree.bodies[static_cast<size_t>(k)].mimic_multiplier : 1.0; };
    double Mcc = b.armature;
    for (int k = 0; k < n; ++k) {
      for (int l = 0; l < n; ++l) {
        if (tree.coordinate(k) == c && tree.coordinate(l) == c) Mcc += scale(k) * scale(l) * mass_entry(tree, Ic, k, l);
      }
    }
    if (Mcc > 1e-12) {
      ++c;
      continue;
    }
    std::ostringstream s;
    s << urdf_name << ": joint '" << b.joint_name << "' moves no inertia about its axis (link '" << b.link_name
      << "' and everything below it" << (tree.has_mimic() ? ", and the mimic joints that follow it" : "") << ": M(0)[" << c
      << "][" << c << "] = " << Mcc
      << "), so the mass matrix is singular: give a link it moves an <inertial>, give the joint an armature in "
         "robot.yaml, or lock it under locked_joints";
    throw Error(s.str());
  }
}

}  // namespace codegen
