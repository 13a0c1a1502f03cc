// Spatial algebra used by the generated dynamics code (Featherstone, "Rigid Body Dynamics
// Algorithms", ch. 2), in world coordinates: every motion and force is expressed in Plücker
// coordinates at the world origin, so that tree sums need no transforms.
//
// Small fixed-size types only; everything inline, noexcept, allocation-free.
#pragma once

#include <Eigen/Core>

// Everything here is forced inline: these are a few flops each and the generated passes call
// them hundreds of times; a call (and the struct copies around it) would cost more than the work.
#define RBD_INLINE [[gnu::always_inline]] inline

namespace rbd {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;

// a x b in plain scalar code (Eigen's vectorised cross reads a fourth lane and costs more here).
RBD_INLINE Vec3 cross3(const Vec3& a, const Vec3& b) noexcept {
  return Vec3(a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]);
}

RBD_INLINE double dot3(const Vec3& a, const Vec3& b) noexcept { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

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

RBD_INLINE Motion operator+(const Motion& a, const Motion& b) noexcept { return {a.w + b.w, a.v + b.v}; }
RBD_INLINE Motion operator-(const Motion& a, const Motion& b) noexcept { return {a.w - b.w, a.v - b.v}; }
RBD_INLINE Motion operator*(const Motion& a, double s) noexcept { return {a.w * s, a.v * s}; }
RBD_INLINE Motion operator-(const Motion& a) noexcept { return {-a.w, -a.v}; }
RBD_INLINE Force operator+(const Force& a, const Force& b) noexcept { return {a.n + b.n, a.f + b.f}; }
RBD_INLINE Force operator-(const Force& a, const Force& b) noexcept { return {a.n - b.n, a.f - b.f}; }
RBD_INLINE Force operator*(const Force& a, double s) noexcept { return {a.n * s, a.f * s}; }
RBD_INLINE Force operator-(const Force& a) noexcept { return {-a.n, -a.f}; }
RBD_INLINE Force& operator+=(Force& a, const Force& b) noexcept {
  a.n += b.n;
  a.f += b.f;
  return a;
}

// m . f (power pairing of a motion and a force).
RBD_INLINE double dot(const Motion& m, const Force& f) noexcept {
  return m.w[0] * f.n[0] + m.w[1] * f.n[1] + m.w[2] * f.n[2] + m.v[0] * f.f[0] + m.v[1] * f.f[1] + m.v[2] * f.f[2];
}

// a x b, the motion cross product.
RBD_INLINE Motion cross(const Motion& a, const Motion& b) noexcept {
  return {cross3(a.w, b.w), cross3(a.w, b.v) + cross3(a.v, b.w)};
}

// a x* f, the force cross product.
RBD_INLINE Force cross(const Motion& a, const Force& f) noexcept {
  return {cross3(a.w, f.n) + cross3(a.v, f.f), cross3(a.w, f.f)};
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

RBD_INLINE Inertia& operator+=(Inertia& a, const Inertia& b) noexcept {
  a.m += b.m;
  a.h += b.h;
  a.I += b.I;
  return a;
}

// Y x.
RBD_INLINE Force operator*(const Inertia& Y, const Motion& x) noexcept {
  const Mat3& I = Y.I;
  const Vec3 &w = x.w, &v = x.v, &h = Y.h;
  return {Vec3(I(0, 0) * w[0] + I(0, 1) * w[1] + I(0, 2) * w[2] + h[1] * v[2] - h[2] * v[1],
               I(1, 0) * w[0] + I(1, 1) * w[1] + I(1, 2) * w[2] + h[2] * v[0] - h[0] * v[2],
               I(2, 0) * w[0] + I(2, 1) * w[1] + I(2, 2) * w[2] + h[0] * v[1] - h[1] * v[0]),
          Vec3(Y.m * v[0] - h[1] * w[2] + h[2] * w[1], Y.m * v[1] - h[2] * w[0] + h[0] * w[2],
               Y.m * v[2] - h[0] * w[1] + h[1] * w[0])};
}

// The inertia of a body given in its own frame (m, h, I about the body origin), expressed at
// the world origin for a body frame at rotation R, position p:
//   h' = R h + m p,
//   I' = R I R^T - (p hR^T + hR p^T) + 2 (hR.p) 1 - m (p p^T - |p|^2 1),   hR = R h
// (parallel-axis theorem through the centre of mass, with a^ b^ = b a^T - (a.b) 1).
RBD_INLINE Inertia to_world(double m, const Vec3& h, const Mat3& I, const Mat3& R, const Vec3& p) noexcept {
  // Plain scalar code: Eigen's expression machinery costs ~2x the instructions at this size.
  const double* r = R.data();  // column-major: r[3 * col + row]
  const auto Rm = [r](int i, int j) { return r[3 * j + i]; };
  double hr[3], RI[3][3];
  for (int i = 0; i < 3; ++i) {
    hr[i] = Rm(i, 0) * h[0] + Rm(i, 1) * h[1] + Rm(i, 2) * h[2];
    for (int j = 0; j < 3; ++j) RI[i][j] = Rm(i, 0) * I(0, j) + Rm(i, 1) * I(1, j) + Rm(i, 2) * I(2, j);
  }
  const double d = 2.0 * (hr[0] * p[0] + hr[1] * p[1] + hr[2] * p[2]) + m * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
  Inertia Y;
  Y.m = m;
  for (int i = 0; i < 3; ++i) Y.h[i] = hr[i] + m * p[i];
  for (int c = 0; c < 3; ++c) {
    for (int i = c; i < 3; ++i) {  // symmetric: the lower triangle, mirrored
      const double w = RI[i][0] * Rm(c, 0) + RI[i][1] * Rm(c, 1) + RI[i][2] * Rm(c, 2) - p[i] * hr[c] - hr[i] * p[c] -
                       m * p[i] * p[c] + (i == c ? d : 0.0);
      Y.I(i, c) = w;
      Y.I(c, i) = w;
    }
  }
  return Y;
}

// d/dt Y of a rigid-body inertia Y moving with twist v (= v x* Y - Y v x):
//   m' = 0, h' = w x h + m u, I' = w^ I - I w^ - (h u^T + u h^T) + 2 (u.h) 1.
RBD_INLINE Inertia variation(const Inertia& Y, const Motion& v) noexcept {
  const Vec3 &w = v.w, &u = v.v, &h = Y.h;
  const Mat3& I = Y.I;
  double P[3][3];  // P = w^ I, column c = w x I.col(c)
  for (int c = 0; c < 3; ++c) {
    P[0][c] = w[1] * I(2, c) - w[2] * I(1, c);
    P[1][c] = w[2] * I(0, c) - w[0] * I(2, c);
    P[2][c] = w[0] * I(1, c) - w[1] * I(0, c);
  }
  const double uh2 = 2.0 * (u[0] * h[0] + u[1] * h[1] + u[2] * h[2]);
  Inertia D;
  D.m = 0.0;
  D.h = Vec3(w[1] * h[2] - w[2] * h[1] + Y.m * u[0], w[2] * h[0] - w[0] * h[2] + Y.m * u[1],
             w[0] * h[1] - w[1] * h[0] + Y.m * u[2]);
  for (int c = 0; c < 3; ++c) {
    for (int r = c; r < 3; ++r) {
      const double x = P[r][c] + P[c][r] - h[r] * u[c] - u[r] * h[c] + (r == c ? uh2 : 0.0);
      D.I(r, c) = x;
      D.I(c, r) = x;
    }
  }
  return D;
}

// 6x6 matrix of an inertia (angular rows/cols first), for the articulated-body algorithm.
using Mat6 = Eigen::Matrix<double, 6, 6>;
using Vec6 = Eigen::Matrix<double, 6, 1>;

RBD_INLINE Mat6 to_matrix(const Inertia& Y) noexcept {
  Mat6 M;
  Mat3 hx;
  hx << 0.0, -Y.h.z(), Y.h.y(), Y.h.z(), 0.0, -Y.h.x(), -Y.h.y(), Y.h.x(), 0.0;
  M.topLeftCorner<3, 3>() = Y.I;
  M.topRightCorner<3, 3>() = hx;
  M.bottomLeftCorner<3, 3>() = hx.transpose();
  M.bottomRightCorner<3, 3>() = Y.m * Mat3::Identity();
  return M;
}

RBD_INLINE Vec6 to_vector(const Motion& m) noexcept {
  Vec6 x;
  x[0] = m.w[0], x[1] = m.w[1], x[2] = m.w[2], x[3] = m.v[0], x[4] = m.v[1], x[5] = m.v[2];
  return x;
}
RBD_INLINE Vec6 to_vector(const Force& f) noexcept {
  Vec6 x;
  x[0] = f.n[0], x[1] = f.n[1], x[2] = f.n[2], x[3] = f.f[0], x[4] = f.f[1], x[5] = f.f[2];
  return x;
}
RBD_INLINE Motion to_motion(const Vec6& x) noexcept { return {x.head<3>(), x.tail<3>()}; }
RBD_INLINE Force to_force(const Vec6& x) noexcept { return {x.head<3>(), x.tail<3>()}; }

}  // namespace rbd

namespace rbd {

// Symmetric 6x6 matrix (articulated-body inertia), lower triangle packed column by column:
// 21 numbers instead of 36, no temporaries in the ABA backward pass.
struct SymMat6 {
  double a[21];
  [[gnu::always_inline]] static constexpr int index(int r, int c) noexcept {  // r >= c
    return c * 6 - c * (c - 1) / 2 + (r - c);
  }
  [[gnu::always_inline]] double operator()(int r, int c) const noexcept { return r >= c ? a[index(r, c)] : a[index(c, r)]; }
};

RBD_INLINE SymMat6 to_sym(const Inertia& Y) noexcept {
  // columns of [I h^; h^T m1], lower triangle (row 3+i of column j is h^T(i, j) = h^(j, i))
  const Vec3& h = Y.h;
  return {{Y.I(0, 0), Y.I(1, 0), Y.I(2, 0), 0.0, -h[2], h[1],   // column 0: rows 0..5
           Y.I(1, 1), Y.I(2, 1), h[2], 0.0, -h[0],              // column 1: rows 1..5
           Y.I(2, 2), -h[1], h[0], 0.0,                         // column 2: rows 2..5
           Y.m, 0.0, 0.0,                                       // column 3
           Y.m, 0.0,                                            // column 4
           Y.m}};
}

// y = S x
RBD_INLINE Vec6 operator*(const SymMat6& S, const Vec6& x) noexcept {
  Vec6 y;
#pragma GCC unroll 6
  for (int r = 0; r < 6; ++r) {
    double acc = 0.0;
#pragma GCC unroll 6
    for (int c = 0; c < 6; ++c) acc += S(r, c) * x[c];
    y[r] = acc;
  }
  return y;
}

// P += S - k u u^T
RBD_INLINE void add_downdated(SymMat6& P, const SymMat6& S, const Vec6& u, double k) noexcept {
#pragma GCC unroll 6
  for (int c = 0; c < 6; ++c)
#pragma GCC unroll 6
    for (int r = c; r < 6; ++r) P.a[SymMat6::index(r, c)] += S.a[SymMat6::index(r, c)] - k * u[r] * u[c];
}

}  // namespace rbd
