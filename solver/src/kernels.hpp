// Private small kernels of the backward pass for Nq = Nu joints (AVX2 with a plain Eigen fallback; the
// (16xNu)(Nuxn) products also in AVX-512): Nu x Nu LDL^T (positive-definiteness test, solve, inverse),
// the (16xNu)(Nuxn) products (the 16 x 16 ones skip zero padding columns), the
// value-function assembly with the symmetrisation R + R^T by 4x4-block transposes, the transposes of a
// node's A and B into the padded layout, and a vectorised finiteness test.
#pragma once

#include <cmath>
#include <type_traits>

#include "solver/types.hpp"

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace solver::generic::detail {

// LDL^T factorisation of a symmetric Nu x Nu matrix (lower triangle read): H = L D L^T, L unit lower.
// Returns false unless every pivot is positive and finite (H not positive definite).
template <int Nq>
struct Ldlt {
  double L[kNu<Nq>][kNu<Nq>];  // strictly lower part used
  double d_inv[kNu<Nq>];
};
template <int Nq>
inline bool ldlt(const MatrixU<Nq>& H, Ldlt<Nq>& f) noexcept {
  double LD[kNu<Nq>][kNu<Nq>];  // L(i,j) * D(j)
#pragma GCC unroll 7
  for (int j = 0; j < kNu<Nq>; ++j) {
    double d = H(j, j);
#pragma GCC unroll 7
    for (int k = 0; k < j; ++k) d -= f.L[j][k] * LD[j][k];
    if (!(d > 0.0) || !std::isfinite(d)) return false;
    const double di = 1.0 / d;
    f.d_inv[j] = di;
#pragma GCC unroll 7
    for (int i = j + 1; i < kNu<Nq>; ++i) {
      double s = H(i, j);
#pragma GCC unroll 7
      for (int k = 0; k < j; ++k) s -= f.L[i][k] * LD[j][k];
      LD[i][j] = s;
      f.L[i][j] = s * di;
    }
  }
  return true;
}
// Hinv = L^-T D^-1 L^-1 (symmetric).
template <int Nq>
inline void ldlt_inverse(const Ldlt<Nq>& f, MatrixU<Nq>& Hinv) noexcept {
  double M[kNu<Nq>][kNu<Nq>];  // L^-1, unit lower (only the lower triangle is used)
#pragma GCC unroll 7
  for (int j = 0; j < kNu<Nq>; ++j) {
    M[j][j] = 1.0;
#pragma GCC unroll 7
    for (int i = j + 1; i < kNu<Nq>; ++i) {
      double t = -f.L[i][j];
#pragma GCC unroll 7
      for (int k = j + 1; k < i; ++k) t -= f.L[i][k] * M[k][j];
      M[i][j] = t;
    }
  }
  double DM[kNu<Nq>][kNu<Nq>];  // D^-1 L^-1
#pragma GCC unroll 7
  for (int k = 0; k < kNu<Nq>; ++k)
#pragma GCC unroll 7
    for (int j = 0; j <= k; ++j) DM[k][j] = f.d_inv[k] * M[k][j];
#pragma GCC unroll 7
  for (int j = 0; j < kNu<Nq>; ++j) {
#pragma GCC unroll 7
    for (int i = j; i < kNu<Nq>; ++i) {
      double t = 0.0;
#pragma GCC unroll 7
      for (int k = i; k < kNu<Nq>; ++k) t += M[k][i] * DM[k][j];
      Hinv(i, j) = t;
      Hinv(j, i) = t;
    }
  }
}

// x = H^-1 b
template <int Nq>
inline void ldlt_solve(const Ldlt<Nq>& f, const VectorU<Nq>& b, VectorU<Nq>& x) noexcept {
#pragma GCC unroll 7
  for (int i = 0; i < kNu<Nq>; ++i) {
    double s = b(i);
#pragma GCC unroll 7
    for (int k = 0; k < i; ++k) s -= f.L[i][k] * x(k);
    x(i) = s;
  }
#pragma GCC unroll 7
  for (int i = 0; i < kNu<Nq>; ++i) x(i) *= f.d_inv[i];
#pragma GCC unroll 7
  for (int i = kNu<Nq> - 1; i >= 0; --i) {
    double s = x(i);
#pragma GCC unroll 7
    for (int k = i + 1; k < kNu<Nq>; ++k) s -= f.L[k][i] * x(k);
    x(i) = s;
  }
}
// The broadcast operand of gemm16: element (k, j) = p[k * SK + j * sj] (any layout, e.g. a transposed
// view without a copy). SK is a compile-time stride so that the addresses fold into the loads.
template <int SK>
struct Operand {
  const double* p;
  int sj;
};
// Column-major Nu x n (leading dimension ld), and the transpose of a column-major 16xNu matrix.
inline Operand<1> col_major(const double* p, int ld) noexcept { return {p, ld}; }
template <int Nq>
inline Operand<kNp> transposed16(const MatrixPU<Nq>& M) noexcept { return {M.data(), 1}; }

// C (16 x n) [+]= A (16 x Nu) * B (Nu x n), column-major C and A: one definition per ISA.
#if defined(__AVX512F__)
// AVX-512 (the -march=native benchmark build; its effect on the backward phase: bench/README.md): a
// column of 16 is two 512-bit registers, A's seven columns (14 registers) stay loaded, four output columns
// per pass.
template <int Nq>
struct Columns16 {
  __m512d a[kNu<Nq>][2];
};
template <int Nq>
[[gnu::always_inline]] inline void load_columns(const MatrixPU<Nq>& A, Columns16<Nq>& c) noexcept {
  const double* a = A.data();
#pragma GCC unroll 7
  for (int k = 0; k < kNu<Nq>; ++k) c.a[k][0] = _mm512_loadu_pd(a + k * kNp), c.a[k][1] = _mm512_loadu_pd(a + k * kNp + 8);
}
// Output columns j .. j + m - 1 of C [+]= A B.
template <int Nq, int m, bool Accumulate, int SK>
[[gnu::always_inline]] inline void gemm16_columns(const Columns16<Nq>& A, const Operand<SK>& B, double* C, int j) noexcept {
  __m512d x[m][2];
#pragma GCC unroll 4
  for (int c = 0; c < m; ++c) {
    if constexpr (Accumulate) {
      x[c][0] = _mm512_loadu_pd(C + (j + c) * kNp), x[c][1] = _mm512_loadu_pd(C + (j + c) * kNp + 8);
    } else {
      x[c][0] = x[c][1] = _mm512_setzero_pd();
    }
  }
#pragma GCC unroll 7
  for (int k = 0; k < kNu<Nq>; ++k) {
#pragma GCC unroll 4
    for (int c = 0; c < m; ++c) {
      const __m512d s = _mm512_set1_pd(B.p[k * SK + (j + c) * B.sj]);
      x[c][0] = _mm512_fmadd_pd(A.a[k][0], s, x[c][0]), x[c][1] = _mm512_fmadd_pd(A.a[k][1], s, x[c][1]);
    }
  }
#pragma GCC unroll 4
  for (int c = 0; c < m; ++c) _mm512_storeu_pd(C + (j + c) * kNp, x[c][0]), _mm512_storeu_pd(C + (j + c) * kNp + 8, x[c][1]);
}
// Columns [j0, j0 + n) in passes of four.
template <int Nq, int n, bool Accumulate, int SK>
[[gnu::always_inline]] inline void gemm16_range(const Columns16<Nq>& A, const Operand<SK>& B, double* C, int j0) noexcept {
#pragma GCC unroll 4
  for (int j = 0; j + 4 <= n; j += 4) gemm16_columns<Nq, 4, Accumulate>(A, B, C, j0 + j);
  if constexpr (n % 4 != 0) gemm16_columns<Nq, n % 4, Accumulate>(A, B, C, j0 + n - n % 4);
}
template <int Nq, int n, bool Accumulate, int SK>
inline void gemm16xu(const MatrixPU<Nq>& A, const Operand<SK>& B, double* C) noexcept {
  Columns16<Nq> a;
  load_columns(A, a);
  gemm16_range<Nq, n, Accumulate>(a, B, C, 0);
}
// C (16 x 16) [+]= A B where B's padding columns (Nq .. 7, 8 + Nq .. 15) are zero: only the real columns
// are computed; the padding columns of C are set to zero (left as they are when accumulating).
template <int Nq, bool Accumulate, int SK>
inline void gemm16x16_padded(const MatrixPU<Nq>& A, const Operand<SK>& B, double* C) noexcept {
  Columns16<Nq> a;
  load_columns(A, a);
  gemm16_range<Nq, kNq<Nq>, Accumulate>(a, B, C, 0);
  gemm16_range<Nq, kNv<Nq>, Accumulate>(a, B, C, kVOff);
  if constexpr (!Accumulate) {
#pragma GCC unroll 8
    for (int j = kNq<Nq>; j < kVOff; ++j) {
      _mm512_storeu_pd(C + j * kNp, _mm512_setzero_pd()), _mm512_storeu_pd(C + j * kNp + 8, _mm512_setzero_pd());
      _mm512_storeu_pd(C + (j + kVOff) * kNp, _mm512_setzero_pd()), _mm512_storeu_pd(C + (j + kVOff) * kNp + 8, _mm512_setzero_pd());
    }
  }
}
#elif defined(__AVX2__)
// AVX2: output columns j0 and j1 of C from columns j0 and j1 of B in one pass (j0 alone unless Two): the
// two share the A loads (8 accumulators).
template <int Nq, bool Accumulate, bool Two, int SK>
[[gnu::always_inline]] inline void gemm16_pair(const double* a, const Operand<SK>& B, double* C, int j0, int j1) noexcept {
  double* c0 = C + j0 * kNp;
  double* c1 = C + j1 * kNp;
  const double* b0 = B.p + j0 * B.sj;
  const double* b1 = B.p + j1 * B.sj;
  __m256d x0, x1, x2, x3, y0, y1, y2, y3;
  if constexpr (Accumulate) {
    x0 = _mm256_loadu_pd(c0), x1 = _mm256_loadu_pd(c0 + 4), x2 = _mm256_loadu_pd(c0 + 8), x3 = _mm256_loadu_pd(c0 + 12);
    if constexpr (Two) {
      y0 = _mm256_loadu_pd(c1), y1 = _mm256_loadu_pd(c1 + 4), y2 = _mm256_loadu_pd(c1 + 8), y3 = _mm256_loadu_pd(c1 + 12);
    }
  } else {
    x0 = x1 = x2 = x3 = _mm256_setzero_pd();
    if constexpr (Two) y0 = y1 = y2 = y3 = _mm256_setzero_pd();
  }
#pragma GCC unroll 7
  for (int k = 0; k < kNu<Nq>; ++k) {
    const double* ak = a + k * kNp;
    const __m256d a0 = _mm256_loadu_pd(ak), a1 = _mm256_loadu_pd(ak + 4), a2 = _mm256_loadu_pd(ak + 8),
                  a3 = _mm256_loadu_pd(ak + 12);
    const __m256d s0 = _mm256_broadcast_sd(b0 + k * SK);
    x0 = _mm256_fmadd_pd(a0, s0, x0), x1 = _mm256_fmadd_pd(a1, s0, x1);
    x2 = _mm256_fmadd_pd(a2, s0, x2), x3 = _mm256_fmadd_pd(a3, s0, x3);
    if constexpr (Two) {
      const __m256d s1 = _mm256_broadcast_sd(b1 + k * SK);
      y0 = _mm256_fmadd_pd(a0, s1, y0), y1 = _mm256_fmadd_pd(a1, s1, y1);
      y2 = _mm256_fmadd_pd(a2, s1, y2), y3 = _mm256_fmadd_pd(a3, s1, y3);
    }
  }
  _mm256_storeu_pd(c0, x0), _mm256_storeu_pd(c0 + 4, x1), _mm256_storeu_pd(c0 + 8, x2), _mm256_storeu_pd(c0 + 12, x3);
  if constexpr (Two) {
    _mm256_storeu_pd(c1, y0), _mm256_storeu_pd(c1 + 4, y1), _mm256_storeu_pd(c1 + 8, y2), _mm256_storeu_pd(c1 + 12, y3);
  }
}
template <int Nq, int n, bool Accumulate, int SK>
inline void gemm16xu(const MatrixPU<Nq>& A, const Operand<SK>& B, double* C) noexcept {
#pragma GCC unroll 8
  for (int j = 0; j + 1 < n; j += 2) gemm16_pair<Nq, Accumulate, true>(A.data(), B, C, j, j + 1);
  if constexpr (n % 2 == 1) gemm16_pair<Nq, Accumulate, false>(A.data(), B, C, n - 1, n - 1);
}
// The padding columns (Nq .. 7, 8 + Nq .. 15) of the 16 x 16 column-major C set to zero.
template <int Nq>
[[gnu::always_inline]] inline void zero_padding_columns(double* C) noexcept {
  const __m256d z = _mm256_setzero_pd();
#pragma GCC unroll 8
  for (int j = kNq<Nq>; j < kVOff; ++j) {
#pragma GCC unroll 4
    for (int h = 0; h < kNp; h += 4) _mm256_storeu_pd(C + j * kNp + h, z), _mm256_storeu_pd(C + (j + kVOff) * kNp + h, z);
  }
}
// Column r (0 .. 2 Nq - 1) of the real columns of the padded layout: q columns 0 .. Nq - 1, then v columns.
template <int Nq>
constexpr int real_column(int r) noexcept {
  return r < kNq<Nq> ? r : r - kNq<Nq> + kVOff;
}
// C (16 x 16) [+]= A B where B's padding columns (Nq .. 7, 8 + Nq .. 15) are zero: the 2 Nq real columns
// in pairs across the q / v boundary; the padding columns of C are set to zero (left as they are when
// accumulating).
template <int Nq, bool Accumulate, int SK>
inline void gemm16x16_padded(const MatrixPU<Nq>& A, const Operand<SK>& B, double* C) noexcept {
  static_assert(kNq<Nq> <= kVOff);
#pragma GCC unroll 8
  for (int r = 0; r < 2 * kNq<Nq>; r += 2) gemm16_pair<Nq, Accumulate, true>(A.data(), B, C, real_column<Nq>(r), real_column<Nq>(r + 1));
  if constexpr (!Accumulate) zero_padding_columns<Nq>(C);
}
#else
// Without AVX2: Eigen's product.
template <int Nq, int n, bool Accumulate, int SK>
inline void gemm16xu(const MatrixPU<Nq>& A, const Operand<SK>& B, double* C) noexcept {
  Eigen::Map<Eigen::Matrix<double, kNp, n>> Cm(C);
  Eigen::Matrix<double, kNu<Nq>, n> Bm;
  for (int k = 0; k < kNu<Nq>; ++k)
    for (int jj = 0; jj < n; ++jj) Bm(k, jj) = B.p[k * SK + jj * B.sj];
  if constexpr (Accumulate) {
    Cm.noalias() += A.lazyProduct(Bm);
  } else {
    Cm.noalias() = A.lazyProduct(Bm);
  }
}
// C (16 x 16) [+]= A B: the whole product.
template <int Nq, bool Accumulate, int SK>
inline void gemm16x16_padded(const MatrixPU<Nq>& A, const Operand<SK>& B, double* C) noexcept {
  gemm16xu<Nq, kNp, Accumulate>(A, B, C);
}
#endif

#if defined(__AVX512F__)
// In-register transpose of the 8 x 8 block whose columns are c[0..7] (lane r of c[j] = element (r, j)):
// afterwards lane j of c[i] = element (i, j), i.e. c[i] holds row i.
[[gnu::always_inline]] inline void transpose8(__m512d (&c)[8]) noexcept {
  __m512d t[8], s[8];
#pragma GCC unroll 4
  for (int k = 0; k < 4; ++k) {
    t[2 * k] = _mm512_unpacklo_pd(c[2 * k], c[2 * k + 1]);      // rows 0 2 4 6 of columns 2k, 2k+1
    t[2 * k + 1] = _mm512_unpackhi_pd(c[2 * k], c[2 * k + 1]);  // rows 1 3 5 7
  }
  const __m512i lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0), hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
#pragma GCC unroll 2
  for (int h = 0; h < 8; h += 4) {  // columns h .. h+3: rows {0, 4}, {2, 6}, {1, 5}, {3, 7}
    s[h] = _mm512_permutex2var_pd(t[h], lo, t[h + 2]);
    s[h + 1] = _mm512_permutex2var_pd(t[h], hi, t[h + 2]);
    s[h + 2] = _mm512_permutex2var_pd(t[h + 1], lo, t[h + 3]);
    s[h + 3] = _mm512_permutex2var_pd(t[h + 1], hi, t[h + 3]);
  }
  const __m512i first = _mm512_set_epi64(11, 10, 9, 8, 3, 2, 1, 0), second = _mm512_set_epi64(15, 14, 13, 12, 7, 6, 5, 4);
  constexpr int row[4] = {0, 2, 1, 3};
#pragma GCC unroll 4
  for (int k = 0; k < 4; ++k) {
    c[row[k]] = _mm512_permutex2var_pd(s[k], first, s[k + 4]);
    c[row[k] + 4] = _mm512_permutex2var_pd(s[k], second, s[k + 4]);
  }
}
// The n x n column-major matrix m (n <= 8) transposed into the columns of the padded layout: column i of
// the result, at out + i * ld, is row i of m with zeros in lanes n .. 7 (n columns of eight are written).
template <int n>
[[gnu::always_inline]] inline void transpose_padded(const double* m, double* out, int ld) noexcept {
  static_assert(n >= 1 && n <= 8);
  __m512d c[8];
  constexpr __mmask8 mask = static_cast<__mmask8>((1u << n) - 1u);
#pragma GCC unroll 8
  for (int j = 0; j < 8; ++j) c[j] = j < n ? _mm512_maskz_loadu_pd(mask, m + j * n) : _mm512_setzero_pd();
  transpose8(c);
#pragma GCC unroll 8
  for (int i = 0; i < n; ++i) _mm512_storeu_pd(out + i * ld, c[i]);
}
#endif

// true when every entry is finite and below `huge` in magnitude (Crocoddyl's raiseIfNaN on a whole
// vector/matrix); vectorised.
template <int n>
inline bool all_bounded(const double* x, double huge) noexcept {
#if defined(__AVX2__)
  static_assert(n % 4 == 0);
  const __m256d h = _mm256_set1_pd(huge);
  const __m256d signmask = _mm256_set1_pd(-0.0);
  __m256d ok = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
#pragma GCC unroll 4
  for (int i = 0; i < n; i += 4) {
    const __m256d a = _mm256_andnot_pd(signmask, _mm256_loadu_pd(x + i));
    ok = _mm256_and_pd(ok, _mm256_cmp_pd(a, h, _CMP_LT_OQ));  // false for NaN
  }
  return _mm256_movemask_pd(ok) == 0xF;
#else
  for (int i = 0; i < n; ++i)
    if (!(std::abs(x[i]) < huge)) return false;
  return true;
#endif
}

#if defined(__AVX2__)
// The 4x4 block whose columns are c0 .. c3 transposed: tr[r] holds its row r.
[[gnu::always_inline]] inline void transpose4(__m256d c0, __m256d c1, __m256d c2, __m256d c3, __m256d (&tr)[4]) noexcept {
  const __m256d t0 = _mm256_unpacklo_pd(c0, c1), t1 = _mm256_unpackhi_pd(c0, c1);
  const __m256d t2 = _mm256_unpacklo_pd(c2, c3), t3 = _mm256_unpackhi_pd(c2, c3);
  tr[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
  tr[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  tr[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
  tr[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}
// tr[c] = rows bi .. bi + 3 of column bj + c of R^T, from the 4x4 block of R at rows bj.., columns bi...
[[gnu::always_inline]] inline void transposed_block(const double* r, int bi, int bj, __m256d (&tr)[4]) noexcept {
  const double* src = r + bi * kNp + bj;
  transpose4(_mm256_loadu_pd(src), _mm256_loadu_pd(src + kNp), _mm256_loadu_pd(src + 2 * kNp),
             _mm256_loadu_pd(src + 3 * kNp), tr);
}
#endif
#if defined(__AVX2__) && !defined(__AVX512F__)
// The n x n column-major matrix m (n <= 8) transposed into the columns of the padded layout: column i of
// the result, at out + i * ld, is row i of m with zeros in lanes n .. 7 (n columns of eight are written),
// in 4x4 blocks (masked loads: nothing past m's n x n entries is read).
template <int n>
[[gnu::always_inline]] inline void transpose_padded(const double* m, double* out, int ld) noexcept {
  static_assert(n >= 1 && n <= 8);
  const __m256i lane = _mm256_setr_epi64x(0, 1, 2, 3);
#pragma GCC unroll 2
  for (int rb = 0; rb < n; rb += 4) {
    const __m256i rows = _mm256_cmpgt_epi64(_mm256_set1_epi64x(n - rb), lane);
#pragma GCC unroll 2
    for (int cb = 0; cb < 8; cb += 4) {
      __m256d c[4];
#pragma GCC unroll 4
      for (int j = 0; j < 4; ++j) c[j] = cb + j < n ? _mm256_maskload_pd(m + (cb + j) * n + rb, rows) : _mm256_setzero_pd();
      __m256d tr[4];
      transpose4(c[0], c[1], c[2], c[3], tr);
#pragma GCC unroll 4
      for (int r = 0; r < 4; ++r)
        if (rb + r < n) _mm256_storeu_pd(out + (rb + r) * ld + cb, tr[r]);
    }
  }
}
#endif
#if defined(__AVX2__)
// Block (bi, bj) (rows bi.., columns bj..) of assemble_value_function's V (without mu), column c added into
// sum[c] (four independent sums: no chain of dependent additions through the whole matrix).
[[gnu::always_inline]] inline void value_block(const double* l, const double* p, const double* r, int bi, int bj,
                                               __m256d vdt, __m256d vdt2, double* v, __m256d (&sum)[4]) noexcept {
  __m256d tr[4];
  transposed_block(r, bi, bj, tr);
  const bool rv = bi >= 8, cv = bj >= 8;
#pragma GCC unroll 4
  for (int c = 0; c < 4; ++c) {
    const int col = bj + c;
    const int off = col * kNp + bi;
    __m256d x = _mm256_add_pd(_mm256_add_pd(_mm256_loadu_pd(l + off), _mm256_loadu_pd(r + off)), tr[c]);
    x = _mm256_add_pd(x, _mm256_loadu_pd(p + off));
    if (!rv && cv) {
      x = _mm256_fmadd_pd(vdt, _mm256_loadu_pd(p + off - 8 * kNp), x);  // dt P_qq
    } else if (rv && !cv) {
      x = _mm256_fmadd_pd(vdt, _mm256_loadu_pd(p + off - 8), x);  // dt P_qq
    } else if (rv && cv) {
      const __m256d qq = _mm256_loadu_pd(p + off - 8 * kNp - 8);
      const __m256d qv = _mm256_loadu_pd(p + off - 8);           // P(r-8, c)
      const __m256d vq = _mm256_loadu_pd(p + off - 8 * kNp);     // P(r, c-8)
      x = _mm256_fmadd_pd(vdt, _mm256_add_pd(qv, vq), x);
      x = _mm256_fmadd_pd(vdt2, qq, x);
    }
    _mm256_storeu_pd(v + off, x);
    sum[c] = _mm256_add_pd(sum[c], x);
  }
}
#endif

// V = Lxx + Phi^T P Phi + R + R^T + mu I (real diagonal entries only), in one pass over 4x4 blocks;
// returns the sum of V's entries (for the finiteness test). Phi = [[I, dt I], [0, I]] on the 8-blocks:
//   qq: P_qq   qv: dt P_qq + P_qv   vq: dt P_qq + P_vq   vv: dt^2 P_qq + dt (P_qv + P_vq) + P_vv
template <int Nq>
inline double assemble_value_function(const MatrixP& Lxx, const MatrixP& P, const MatrixP& R, double dt,
                                      double mu, MatrixP& V) noexcept {
#if defined(__AVX2__)
  const double* r = R.data();
  const double* p = P.data();
  const double* l = Lxx.data();
  double* v = V.data();
  const __m256d vdt = _mm256_set1_pd(dt), vdt2 = _mm256_set1_pd(dt * dt);
  __m256d sum[4] = {_mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd(), _mm256_setzero_pd()};
#pragma GCC unroll 4
  for (int bj = 0; bj < kNp; bj += 4) {
#pragma GCC unroll 4
    for (int bi = 0; bi < kNp; bi += 4) value_block(l, p, r, bi, bj, vdt, vdt2, v, sum);
  }
#pragma GCC unroll 7
  for (int i = 0; i < kNq<Nq>; ++i) {
    v[i * kNp + i] += mu;
    v[(i + kVOff) * kNp + i + kVOff] += mu;
  }
  alignas(32) double s4[4];
  _mm256_store_pd(s4, _mm256_add_pd(_mm256_add_pd(sum[0], sum[1]), _mm256_add_pd(sum[2], sum[3])));
  return s4[0] + s4[1] + s4[2] + s4[3] + static_cast<double>(kNx<Nq>) * mu;
#else
  V.template topLeftCorner<8, 8>() = Lxx.template topLeftCorner<8, 8>() + P.template topLeftCorner<8, 8>();
  V.template topRightCorner<8, 8>() = Lxx.template topRightCorner<8, 8>() + dt * P.template topLeftCorner<8, 8>() + P.template topRightCorner<8, 8>();
  V.template bottomLeftCorner<8, 8>() = Lxx.template bottomLeftCorner<8, 8>() + dt * P.template topLeftCorner<8, 8>() + P.template bottomLeftCorner<8, 8>();
  V.template bottomRightCorner<8, 8>() = Lxx.template bottomRightCorner<8, 8>() + dt * dt * P.template topLeftCorner<8, 8>() +
                                dt * (P.template topRightCorner<8, 8>() + P.template bottomLeftCorner<8, 8>()) +
                                P.template bottomRightCorner<8, 8>();
  V += R;
  V += R.transpose();
  V.diagonal().template head<kNq<Nq>>().array() += mu;
  V.diagonal().template segment<kNv<Nq>>(kVOff).array() += mu;
  return V.sum();
#endif
}

}  // namespace solver::generic::detail
