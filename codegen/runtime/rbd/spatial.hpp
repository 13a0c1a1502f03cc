// Spatial algebra used by the generated dynamics code (Featherstone, "Rigid Body Dynamics
// Algorithms", ch. 2), in world coordinates: every motion and force is expressed in Plücker
// coordinates at the world origin, so that tree sums need no transforms.
//
// Small fixed-size types only; everything inline, noexcept, allocation-free.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace rbd {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// Spatial motion (twist / acceleration): angular part w, linear part v of the point at the origin.
struct Motion {
  Vec3 w;
  Vec3 v;
};

// Spatial force (wrench / momentum): moment n about the origin, force f.
struct Force {
  Vec3 n;
  Vec3 f;
};

inline Motion operator+(const Motion& a, const Motion& b) noexcept { return {a.w + b.w, a.v + b.v}; }
inline Motion operator-(const Motion& a, const Motion& b) noexcept { return {a.w - b.w, a.v - b.v}; }
inline Motion operator*(const Motion& a, double s) noexcept { return {a.w * s, a.v * s}; }
inline Motion operator-(const Motion& a) noexcept { return {-a.w, -a.v}; }
inline Force operator+(const Force& a, const Force& b) noexcept { return {a.n + b.n, a.f + b.f}; }
inline Force operator-(const Force& a, const Force& b) noexcept { return {a.n - b.n, a.f - b.f}; }
inline Force operator*(const Force& a, double s) noexcept { return {a.n * s, a.f * s}; }
inline Force operator-(const Force& a) noexcept { return {-a.n, -a.f}; }
inline Force& operator+=(Force& a, const Force& b) noexcept {
  a.n += b.n;
  a.f += b.f;
  return a;
}

// m . f (power pairing of a motion and a force).
inline double dot(const Motion& m, const Force& f) noexcept { return m.w.dot(f.n) + m.v.dot(f.f); }

// a x b, the motion cross product.
inline Motion cross(const Motion& a, const Motion& b) noexcept {
  return {a.w.cross(b.w), a.w.cross(b.v) + a.v.cross(b.w)};
}

// a x* f, the force cross product.
inline Force cross(const Motion& a, const Force& f) noexcept {
  return {a.w.cross(f.n) + a.v.cross(f.f), a.w.cross(f.f)};
}

// A matrix with the structure of a rigid-body inertia about the origin,
//   [ I   h^ ]
//   [ h^T m1 ],   h = m c (first moment), I symmetric (about the origin, not the centre of mass).
// The same structure holds the time derivative of a moving rigid-body inertia (m = 0).
struct Inertia {
  double m;
  Vec3 h;
  Mat3 I;
};

inline Inertia& operator+=(Inertia& a, const Inertia& b) noexcept {
  a.m += b.m;
  a.h += b.h;
  a.I += b.I;
  return a;
}

// Y x.
inline Force operator*(const Inertia& Y, const Motion& x) noexcept {
  return {Y.I * x.w + Y.h.cross(x.v), Y.m * x.v - Y.h.cross(x.w)};
}

// The inertia of a body given in its own frame (m, h, I about the body origin), expressed at
// the world origin for a body frame at rotation R, position p:
//   h' = R h + m p,
//   I' = R I R^T - (p h'^T + h' p^T) + 2 (h'.p) 1 ... written with hR = R h:
//   I' = R I R^T - (p hR^T + hR p^T) + 2 (hR.p) 1 - m (p p^T - |p|^2 1).
inline Inertia to_world(double m, const Vec3& h, const Mat3& I, const Mat3& R, const Vec3& p) noexcept {
  const Vec3 hR = R * h;
  const Mat3 RI = R * I;
  Mat3 Iw = RI * R.transpose();
  const Mat3 cross_terms = p * hR.transpose();
  Iw -= cross_terms + cross_terms.transpose() + m * (p * p.transpose());
  Iw.diagonal().array() += 2.0 * hR.dot(p) + m * p.squaredNorm();
  return {m, hR + m * p, Iw};
}

// d/dt Y of a rigid-body inertia Y moving with twist v (= v x* Y - Y v x):
//   m' = 0, h' = w x h + m u, I' = w^ I - I w^ - (h u^T + u h^T) + 2 (u.h) 1.
inline Inertia variation(const Inertia& Y, const Motion& v) noexcept {
  Mat3 wI;  // w^ I
  const Vec3& w = v.w;
  for (int c = 0; c < 3; ++c) wI.col(c) = w.cross(Y.I.col(c));
  Mat3 Id = wI + wI.transpose();
  const Mat3 hu = Y.h * v.v.transpose();
  Id -= hu + hu.transpose();
  Id.diagonal().array() += 2.0 * v.v.dot(Y.h);
  return {0.0, w.cross(Y.h) + Y.m * v.v, Id};
}

// 6x6 matrix of an inertia (angular rows/cols first), for the articulated-body algorithm.
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

inline Mat6 to_matrix(const Inertia& Y) noexcept {
  Mat6 M;
  Mat3 hx;
  hx << 0.0, -Y.h.z(), Y.h.y(), Y.h.z(), 0.0, -Y.h.x(), -Y.h.y(), Y.h.x(), 0.0;
  M.topLeftCorner<3, 3>() = Y.I;
  M.topRightCorner<3, 3>() = hx;
  M.bottomLeftCorner<3, 3>() = hx.transpose();
  M.bottomRightCorner<3, 3>() = Y.m * Mat3::Identity();
  return M;
}

inline Vec6 to_vector(const Motion& m) noexcept {
  Vec6 x;
  x << m.w, m.v;
  return x;
}
inline Vec6 to_vector(const Force& f) noexcept {
  Vec6 x;
  x << f.n, f.f;
  return x;
}
inline Motion to_motion(const Vec6& x) noexcept { return {x.head<3>(), x.tail<3>()}; }
inline Force to_force(const Vec6& x) noexcept { return {x.head<3>(), x.tail<3>()}; }

}  // namespace rbd
