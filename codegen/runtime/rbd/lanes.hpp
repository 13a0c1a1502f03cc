// Structure-of-arrays spatial algebra: one lane per body. The per-body work of a pass that is not a
// recursion along the tree (world inertias, inertia-times-motion products, cross products) and the
// O(n^2) entries of the derivative matrices then run on kWidth bodies at once. A Pack is kWidth
// doubles: eight, one 512-bit register, where the ISA has AVX-512 (a 7-joint arm in one pack), else
// four, one 256-bit register with AVX2 + FMA (the deployable x86-64-v3 build) or a pair of SSE2
// registers on older ISAs. GCC/Clang vector extensions, so every ISA level compiles the same source
// (two AVX-512 intrinsics: the masked load and store of a partial pack). The generated passes are
// written for one width (robot-codegen --lane-width, chosen by the build from the same ISA test) and
// check it with a static_assert.
//
// Layout: an array `Block<N> x[P]` (P = ceil(n / kWidth) packs) holds component c of body i in lane
// i % kWidth of x[i / kWidth].c[c] ("array of structures of arrays"). Padding lanes hold finite values
// (zeros) and are never read back. World coordinates, Pluecker conventions and formulas as in spatial.hpp.
#pragma once

#include <cstddef>
#include <cstring>
#include <utility>
#ifdef __AVX512F__
#include <immintrin.h>  // the masked load and store of a partial pack
#endif

#include "rbd/spatial.hpp"

namespace rbd::lanes {

#ifdef __AVX512F__
inline constexpr int kWidth = 8;
#else
inline constexpr int kWidth = 4;
#endif
typedef double Pack __attribute__((vector_size(8 * kWidth)));
typedef long long Mask __attribute__((vector_size(8 * kWidth)));  // per lane: -1 selects, 0 rejects

// N components of one quantity for kWidth bodies.
template <int N>
struct Block {
  Pack c[N];
};
using Vec3 = Block<3>;
using Spatial = Block<6>;   // motion (w, v) or force (n, f): c[0..2] angular / moment, c[3..5] linear / force
using Rotation = Block<9>;  // row-major: c[3 * row + col]
// Rigid-body inertia about the world origin (spatial.hpp's Inertia): mass, first moment h = m c and the
// symmetric rotational inertia I, in this order.
using Inertia = Block<10>;
inline constexpr int kM = 0, kH = 1, kI = 4;                             // Inertia: c[kM], c[kH + i], c[kI + XX..YZ]
inline constexpr int XX = 0, YY = 1, ZZ = 2, XY = 3, XZ = 4, YZ = 5;  // order of I

// ---- one body inside the lanes (recursions along the tree) ----------------------------------------
// The components of one body as plain numbers (a constant, or what the O(n^2) kernels broadcast).
template <int N>
struct Row {
  double c[N];
};
template <int N>
RBD_INLINE double get(const Block<N>* x, int body, int comp) noexcept {
  return x[body / kWidth].c[comp][body % kWidth];
}
template <int N>
RBD_INLINE void set(Block<N>* x, int body, int comp, double value) noexcept {
  x[body / kWidth].c[comp][body % kWidth] = value;
}
// x[i] = a[j] + s * b[k]
template <int N>
RBD_INLINE void set_axpy(Block<N>* x, int i, const Block<N>* a, int j, const Block<N>* b, int k, double s) noexcept {
  for (int c = 0; c < N; ++c) set(x, i, c, get(a, j, c) + get(b, k, c) * s);
}
// x[i] = a + s * b[k] (a: one lane's value)
template <int N>
RBD_INLINE void set_axpy(Block<N>* x, int i, const Row<N>& a, const Block<N>* b, int k, double s) noexcept {
  for (int c = 0; c < N; ++c) set(x, i, c, a.c[c] + get(b, k, c) * s);
}
// x[i] = s * b[k]
template <int N>
RBD_INLINE void set_scaled(Block<N>* x, int i, const Block<N>* b, int k, double s) noexcept {
  for (int c = 0; c < N; ++c) set(x, i, c, get(b, k, c) * s);
}
// x[i] = a[j]
template <int N>
RBD_INLINE void set_copy(Block<N>* x, int i, const Block<N>* a, int j) noexcept {
  for (int c = 0; c < N; ++c) set(x, i, c, get(a, j, c));
}
// x[i] = value
template <int N>
RBD_INLINE void set_value(Block<N>* x, int i, const Row<N>& value) noexcept {
  for (int c = 0; c < N; ++c) set(x, i, c, value.c[c]);
}
// x[parent] += x[i]: composite sums over subtrees, leaves first.
template <int N>
RBD_INLINE void accumulate(Block<N>* x, int parent, int i) noexcept {
  for (int c = 0; c < N; ++c) set(x, parent, c, get(x, parent, c) + get(x, i, c));
}
template <int N>
RBD_INLINE Row<N> row(const Block<N>* x, int i) noexcept {
  Row<N> r;
  for (int c = 0; c < N; ++c) r.c[c] = get(x, i, c);
  return r;
}
// Body i's motion or force out of the lanes, as a spatial.hpp Motion.
RBD_INLINE ::rbd::Motion motion(const Block<6>* x, int i) noexcept {
  return {::rbd::Vec3(get(x, i, 0), get(x, i, 1), get(x, i, 2)), ::rbd::Vec3(get(x, i, 3), get(x, i, 4), get(x, i, 5))};
}
// A pack from kWidth numbers f(0) .. f(kWidth - 1), built in registers.
template <class F, std::size_t... L>
RBD_INLINE Pack pack_of(F f, std::index_sequence<L...>) noexcept {
  return Pack{f(static_cast<int>(L))...};
}
template <class F>
RBD_INLINE Pack pack_of(F f) noexcept {
  return pack_of(f, std::make_index_sequence<kWidth>{});
}

// Poses of bodies first .. first + count - 1 (count <= kWidth; world rotations R[] and origins p[]) into
// one pack, padding lanes zero: each component built from kWidth numbers in registers (no lane-by-lane
// stores that a vector load would then wait for).
RBD_INLINE void gather_poses(Rotation& Rl, Vec3& pl, const Mat3* R, const ::rbd::Vec3* p, int first, int count) noexcept {
  const auto pack = [&](auto value) { return pack_of([&](int l) { return l < count ? value(first + l) : 0.0; }); };
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) Rl.c[3 * r + c] = pack([&](int i) { return R[i](r, c); });
    pl.c[r] = pack([&](int i) { return p[i][r]; });
  }
}
// Pose of body i (rotation and origin in the world) into the lanes.
RBD_INLINE void set_pose(Rotation* R, Vec3* p, int i, const Mat3& Ri, const ::rbd::Vec3& pi) noexcept {
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) set(R, i, 3 * r + c, Ri(r, c));
    set(p, i, r, pi[r]);
  }
}

// The mask of lane l alone.
template <std::size_t... L>
RBD_INLINE Mask lane_mask(int l, std::index_sequence<L...>) noexcept {
  return Mask{(static_cast<int>(L) == l ? -1LL : 0LL)...};
}
RBD_INLINE Mask lane_mask(int l) noexcept { return lane_mask(l, std::make_index_sequence<kWidth>{}); }
// x[i] += a[j], and x[i] += value, as whole-pack operations (a broadcast added under the lane's mask): a
// scalar read-modify-write of one lane in memory, followed by the next scan's load of the whole pack,
// cannot be store-forwarded.
template <int N>
RBD_INLINE void add_lane(Block<N>* x, int i, const Block<N>* a, int j) noexcept {
  const Mask m = lane_mask(i % kWidth);
  for (int c = 0; c < N; ++c) {
    const Pack b = Pack{} + a[j / kWidth].c[c][j % kWidth];
    x[i / kWidth].c[c] += m ? b : Pack{};
  }
}
template <int N>
RBD_INLINE void add_value(Block<N>* x, int i, const Row<N>& value) noexcept {
  const Mask m = lane_mask(i % kWidth);
  for (int c = 0; c < N; ++c) x[i / kWidth].c[c] += m ? Pack{} + value.c[c] : Pack{};
}

// ---- scans along a chain of kWidth bodies inside one pack (body of lane l the parent of lane l + 1) ----
// x moved up by S lanes (lane l gets x[l - S], zeros below S) and down by S lanes (lane l gets x[l + S],
// zeros above kWidth - 1 - S): one shuffle each.
template <int S, std::size_t... L>
RBD_INLINE Pack shifted_up(Pack x, std::index_sequence<L...>) noexcept {
  return __builtin_shufflevector(Pack{}, x, (static_cast<int>(L) < S ? 0 : kWidth + static_cast<int>(L) - S)...);
}
template <int S, std::size_t... L>
RBD_INLINE Pack shifted_down(Pack x, std::index_sequence<L...>) noexcept {
  return __builtin_shufflevector(x, Pack{}, (static_cast<int>(L) + S < kWidth ? static_cast<int>(L) + S : kWidth)...);
}
// Scans in place over the lanes, log2 kWidth steps (+ the lanes 1 away, + the lanes 2 away, ...), written once
// for both directions (as a macro: a shared template below them, one more inlined call, changes GCC's code
// for the whole node pass):
//   prefix_sums (root to leaves: velocities, accelerations): lane l gets lanes 0..l;
//   suffix_sums (leaves to root: composite sums over subtrees): lane l gets lanes l..kWidth - 1.
#define RBD_LANE_SCAN(name, shift)                    \
  template <int N>                                    \
  RBD_INLINE void name(Block<N>& x) noexcept {        \
    constexpr auto L = std::make_index_sequence<kWidth>{}; \
    for (int c = 0; c < N; ++c) {                     \
      Pack a = x.c[c] + shift<1>(x.c[c], L);          \
      a += shift<2>(a, L);                            \
      if constexpr (kWidth == 8) a += shift<4>(a, L); \
      x.c[c] = a;                                     \
    }                                                 \
  }
RBD_LANE_SCAN(prefix_sums, shifted_up)
RBD_LANE_SCAN(suffix_sums, shifted_down)
#undef RBD_LANE_SCAN
static_assert(kWidth == 4 || kWidth == 8, "the scans take log2(kWidth) steps for these widths");
// Lane L of x in every lane (one shuffle in registers; an element read of a pack in an array goes
// through memory).
template <int L, std::size_t... I>
RBD_INLINE Pack splat(Pack x, std::index_sequence<I...>) noexcept {
  return __builtin_shufflevector(x, x, ((void)I, L)...);
}
template <int L>
RBD_INLINE Pack splat(Pack x) noexcept {
  return splat<L>(x, std::make_index_sequence<kWidth>{});
}
// Every component moved up by one lane (lane l gets lane l - 1, lane 0 zero): in a chain pack, each
// body's parent's value but the first body's.
template <int N>
RBD_INLINE Block<N> shifted_up_one(const Block<N>& x) noexcept {
  Block<N> r;
  for (int c = 0; c < N; ++c) r.c[c] = shifted_up<1>(x.c[c], std::make_index_sequence<kWidth>{});
  return r;
}

// ---- lane-wise algebra (kWidth bodies per call) ---------------------------------------------------
// m ? a : b per lane.
RBD_INLINE Pack select(Mask m, Pack a, Pack b) noexcept { return m ? a : b; }
RBD_INLINE Vec3 cross(const Vec3& a, const Vec3& b) noexcept {
  return {{a.c[1] * b.c[2] - a.c[2] * b.c[1], a.c[2] * b.c[0] - a.c[0] * b.c[2], a.c[0] * b.c[1] - a.c[1] * b.c[0]}};
}
RBD_INLINE Pack dot(const Vec3& a, const Vec3& b) noexcept { return a.c[0] * b.c[0] + a.c[1] * b.c[1] + a.c[2] * b.c[2]; }
RBD_INLINE Vec3 angular(const Spatial& x) noexcept { return {{x.c[0], x.c[1], x.c[2]}}; }
RBD_INLINE Vec3 linear(const Spatial& x) noexcept { return {{x.c[3], x.c[4], x.c[5]}}; }
template <int N>
RBD_INLINE Block<N> operator+(const Block<N>& a, const Block<N>& b) noexcept {
  Block<N> r;
  for (int c = 0; c < N; ++c) r.c[c] = a.c[c] + b.c[c];
  return r;
}
template <int N>
RBD_INLINE Block<N> operator-(const Block<N>& a, const Block<N>& b) noexcept {
  Block<N> r;
  for (int c = 0; c < N; ++c) r.c[c] = a.c[c] - b.c[c];
  return r;
}
template <int N>
RBD_INLINE Block<N> operator-(const Block<N>& a) noexcept {
  Block<N> r;
  for (int c = 0; c < N; ++c) r.c[c] = -a.c[c];
  return r;
}
template <int N>
RBD_INLINE Block<N> operator*(const Block<N>& a, Pack s) noexcept {
  Block<N> r;
  for (int c = 0; c < N; ++c) r.c[c] = a.c[c] * s;
  return r;
}
template <int N>
RBD_INLINE Block<N> operator*(const Block<N>& a, double s) noexcept {
  Block<N> r;
  for (int c = 0; c < N; ++c) r.c[c] = a.c[c] * s;
  return r;
}
template <int N>
RBD_INLINE Block<N>& operator+=(Block<N>& a, const Block<N>& b) noexcept {
  for (int c = 0; c < N; ++c) a.c[c] += b.c[c];
  return a;
}
RBD_INLINE Pack dot(const Spatial& m, const Spatial& f) noexcept {
  return m.c[0] * f.c[0] + m.c[1] * f.c[1] + m.c[2] * f.c[2] + m.c[3] * f.c[3] + m.c[4] * f.c[4] + m.c[5] * f.c[5];
}
// a x b (motion cross product).
RBD_INLINE Spatial cross_motion(const Spatial& a, const Spatial& b) noexcept {
  const Vec3 w = cross(angular(a), angular(b)), x = cross(angular(a), linear(b)), y = cross(linear(a), angular(b));
  return {{w.c[0], w.c[1], w.c[2], x.c[0] + y.c[0], x.c[1] + y.c[1], x.c[2] + y.c[2]}};
}
// a x* f (force cross product).
RBD_INLINE Spatial cross_force(const Spatial& a, const Spatial& f) noexcept {
  const Vec3 x = cross(angular(a), angular(f)), y = cross(linear(a), linear(f)), z = cross(angular(a), linear(f));
  return {{x.c[0] + y.c[0], x.c[1] + y.c[1], x.c[2] + y.c[2], z.c[0], z.c[1], z.c[2]}};
}
// Y x = (I w + h x v, m v - h x w).
RBD_INLINE Spatial operator*(const Inertia& Y, const Spatial& x) noexcept {
  const Pack *w = x.c, *v = x.c + 3, *h = Y.c + kH, *I = Y.c + kI;
  const Pack m = Y.c[kM];
  return {{I[XX] * w[0] + I[XY] * w[1] + I[XZ] * w[2] + h[1] * v[2] - h[2] * v[1],
           I[XY] * w[0] + I[YY] * w[1] + I[YZ] * w[2] + h[2] * v[0] - h[0] * v[2],
           I[XZ] * w[0] + I[YZ] * w[1] + I[ZZ] * w[2] + h[0] * v[1] - h[1] * v[0],
           m * v[0] - h[1] * w[2] + h[2] * w[1], m * v[1] - h[2] * w[0] + h[0] * w[2], m * v[2] - h[0] * w[1] + h[1] * w[0]}};
}

// Joint axes as Pluecker lines: the body z axis a through the body origin p, (a, p x a) for a revolute
// joint, (0, a) for a prismatic one.
RBD_INLINE Spatial joint_axes(const Rotation& R, const Vec3& p, Mask revolute) noexcept {
  const Vec3 a = {{R.c[2], R.c[5], R.c[8]}};
  const Vec3 pa = cross(p, a);
  Spatial s;
  for (int c = 0; c < 3; ++c) {
    s.c[c] = select(revolute, a.c[c], Pack{});
    s.c[3 + c] = select(revolute, pa.c[c], a.c[c]);
  }
  return s;
}

// The six entries of the rotational inertia of Y.
RBD_INLINE void set_rotational(Inertia& Y, Pack xx, Pack yy, Pack zz, Pack xy, Pack xz, Pack yz) noexcept {
  Y.c[kI + XX] = xx;
  Y.c[kI + YY] = yy;
  Y.c[kI + ZZ] = zz;
  Y.c[kI + XY] = xy;
  Y.c[kI + XZ] = xz;
  Y.c[kI + YZ] = yz;
}

// World inertia of bodies given in their own frames (B: m, h, I about the body origin) at rotation R
// and origin p: spatial.hpp's to_world, lane-wise. (Results through a reference: a returned Inertia
// would be built in a temporary and copied.)
RBD_INLINE void to_world(const Inertia& B, const Rotation& Rr, const Vec3& p, Inertia& Y) noexcept {
  const Pack *R = Rr.c, *q = p.c, *Ib = B.c + kI;
  const Pack m = B.c[kM];
  const Pack I[3][3] = {{Ib[XX], Ib[XY], Ib[XZ]}, {Ib[XY], Ib[YY], Ib[YZ]}, {Ib[XZ], Ib[YZ], Ib[ZZ]}};
  Pack hr[3], RI[3][3];
  for (int i = 0; i < 3; ++i) {
    hr[i] = R[3 * i] * B.c[kH] + R[3 * i + 1] * B.c[kH + 1] + R[3 * i + 2] * B.c[kH + 2];
    for (int j = 0; j < 3; ++j) RI[i][j] = R[3 * i] * I[0][j] + R[3 * i + 1] * I[1][j] + R[3 * i + 2] * I[2][j];
  }
  const Pack d = 2.0 * (hr[0] * q[0] + hr[1] * q[1] + hr[2] * q[2]) + m * (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]);
  const auto entry = [&](int i, int c) {
    return RI[i][0] * R[3 * c] + RI[i][1] * R[3 * c + 1] + RI[i][2] * R[3 * c + 2] - q[i] * hr[c] - hr[i] * q[c] -
           m * q[i] * q[c];
  };
  const Pack xx = entry(0, 0) + d, yy = entry(1, 1) + d, zz = entry(2, 2) + d, xy = entry(0, 1), xz = entry(0, 2),
             yz = entry(1, 2);
  Y.c[kM] = m;
  for (int i = 0; i < 3; ++i) Y.c[kH + i] = hr[i] + m * q[i];
  set_rotational(Y, xx, yy, zz, xy, xz, yz);
}

// d/dt Y of an inertia moving with twist x (spatial.hpp's variation): m' = 0, h' = w x h + m u,
// I' = w^ I - I w^ - (h u^T + u h^T) + 2 (u.h) 1.
RBD_INLINE void variation(const Inertia& Y, const Spatial& x, Inertia& D) noexcept {
  const Pack *w = x.c, *u = x.c + 3, *h = Y.c + kH, *I = Y.c + kI;
  const Pack m = Y.c[kM];
  // P = w^ I, P(r, c) = (w x I.col(c))_r; I'(r, c) = P(r, c) + P(c, r) - h_r u_c - u_r h_c (+ 2 u.h on the diagonal)
  const Pack P00 = w[1] * I[XZ] - w[2] * I[XY], P11 = w[2] * I[XY] - w[0] * I[YZ], P22 = w[0] * I[YZ] - w[1] * I[XZ];
  const Pack P01 = w[1] * I[YZ] - w[2] * I[YY], P10 = w[2] * I[XX] - w[0] * I[XZ];
  const Pack P02 = w[1] * I[ZZ] - w[2] * I[YZ], P20 = w[0] * I[XY] - w[1] * I[XX];
  const Pack P12 = w[2] * I[XZ] - w[0] * I[ZZ], P21 = w[0] * I[YY] - w[1] * I[XY];
  const Pack uh2 = 2.0 * (u[0] * h[0] + u[1] * h[1] + u[2] * h[2]);
  const Pack h0 = w[1] * h[2] - w[2] * h[1] + m * u[0], h1 = w[2] * h[0] - w[0] * h[2] + m * u[1],
             h2 = w[0] * h[1] - w[1] * h[0] + m * u[2];
  const Pack xx = 2.0 * (P00 - h[0] * u[0]) + uh2, yy = 2.0 * (P11 - h[1] * u[1]) + uh2, zz = 2.0 * (P22 - h[2] * u[2]) + uh2;
  const Pack xy = P01 + P10 - h[0] * u[1] - u[0] * h[1], xz = P02 + P20 - h[0] * u[2] - u[0] * h[2],
             yz = P12 + P21 - h[1] * u[2] - u[1] * h[2];
  D.c[kM] = Pack{};
  D.c[kH] = h0;
  D.c[kH + 1] = h1;
  D.c[kH + 2] = h2;
  set_rotational(D, xx, yy, zz, xy, xz, yz);
}

// ---- O(n^2) kernels: one body's vector paired with the lanes of all bodies ------------------------
// sum_c a.c[c] x.c[c], a broadcast: a column of a matrix whose entries are pairings.
template <int N>
RBD_INLINE Pack pair(const Row<N>& a, const Block<N>& x) noexcept {
  Pack r = a.c[0] * x.c[0];
  for (int c = 1; c < N; ++c) r += a.c[c] * x.c[c];
  return r;
}

// The first `rows` lanes of packs x[0..] to rows contiguous doubles (an Eigen column). Whole packs and
// then single lanes, never one block copy of the packs' memory: a copy of an odd length reads across
// the boundary of two pack stores just made, which the CPU cannot forward (a stall per column).
// With AVX-512 the partial pack is one masked store (lane by lane it was about a tenth of the node pass).
#ifdef __AVX512F__
RBD_INLINE __mmask8 first_lanes(int n) noexcept { return static_cast<__mmask8>((1u << n) - 1u); }  // n < 8
#endif
RBD_INLINE void store(double* dst, const Pack* x, int rows) noexcept {
  int k = 0;
  for (; kWidth * k + kWidth <= rows; ++k) std::memcpy(dst + kWidth * k, &x[k], sizeof(Pack));
#ifdef __AVX512F__
  if (kWidth * k < rows) _mm512_mask_storeu_pd(dst + kWidth * k, first_lanes(rows - kWidth * k), x[k]);
#else
  for (int l = 0; kWidth * k + l < rows; ++l) dst[kWidth * k + l] = x[k][l];
#endif
}
// Bodies 0 .. count - 1 of x as the columns of a column-major N x count matrix (dst[N j + c] = component
// c of body j): each pack stored whole into an aligned block, then read back by lanes.
template <int N>
RBD_INLINE void store_columns(double* dst, const Block<N>* x, int count) noexcept {
  for (int k = 0; kWidth * k < count; ++k) {
    alignas(sizeof(Pack)) double t[N][kWidth];
    for (int c = 0; c < N; ++c) std::memcpy(t[c], &x[k].c[c], sizeof(Pack));
    for (int l = 0; l < kWidth && kWidth * k + l < count; ++l)
      for (int c = 0; c < N; ++c) dst[N * (kWidth * k + l) + c] = t[c][l];
  }
}
// `rows` contiguous doubles into packs, zero padding (whole packs, then lanes: see store).
template <int P>
RBD_INLINE void load(Pack (&x)[P], const double* src, int rows) noexcept {
  for (int k = 0; k < P; ++k) {
    if (kWidth * k + kWidth <= rows) {
      std::memcpy(&x[k], src + kWidth * k, sizeof(Pack));
    } else if (kWidth * k < rows) {
#ifdef __AVX512F__
      x[k] = _mm512_maskz_loadu_pd(first_lanes(rows - kWidth * k), src + kWidth * k);
#else
      x[k] = Pack{};
      for (int l = 0; kWidth * k + l < rows; ++l) x[k][l] = src[kWidth * k + l];
#endif
    } else {
      x[k] = Pack{};
    }
  }
}

// x = A (b - c) for an N x N matrix A held as columns of packs (A[k]: column k), b N contiguous doubles
// and c packs: the difference in packs, each of its entries broadcast against a column of A.
template <int N, int P>
RBD_INLINE void solved(const Pack (&A)[N][P], const double* b, const Pack (&c)[P], Pack (&x)[P]) noexcept {
  Pack r[P];
  load(r, b, N);
  for (int p = 0; p < P; ++p) r[p] -= c[p];
  for (int p = 0; p < P; ++p) x[p] = A[0][p] * r[0][0];
  for (int k = 1; k < N; ++k)
    for (int p = 0; p < P; ++p) x[p] += A[k][p] * r[k / kWidth][k % kWidth];
}

// outA = -A XA and outB = -A XB for N x N matrices held as columns of packs (A[k]: column k; X[j]:
// column j), written as Eigen columns (N contiguous doubles each): the columns of A stay in registers.
template <int N, int P>
RBD_INLINE void negated_products(const Pack (&A)[N][P], const Pack (&XA)[N][P], const Pack (&XB)[N][P], double* outA,
                                 double* outB) noexcept {
  const auto column = [&A](const Pack (&x)[P], double* out) {
    Pack col[P];
    for (int p = 0; p < P; ++p) col[p] = A[0][p] * x[0][0];
    for (int k = 1; k < N; ++k)
      for (int p = 0; p < P; ++p) col[p] += A[k][p] * x[k / kWidth][k % kWidth];
    for (int p = 0; p < P; ++p) col[p] = -col[p];
    store(out, col, N);
  };
  for (int j = 0; j < N; ++j) {
    column(XA[j], outA + N * j);
    column(XB[j], outB + N * j);
  }
}

}  // namespace rbd::lanes
