// sin and cos of a short array of angles in one vectorisable pass (the joint angles of a
// robot), accurate to ~1 ulp: Cody-Waite reduction by pi/2 with a three-part constant, then the
// Cephes minimax polynomials on [-pi/4, pi/4]. About 4x faster than calling ::sincos per joint.
// Angles beyond +-1e5 rad (where the reduction loses bits) and non-finite angles go through
// ::sincos, so every input gets the libm answer's accuracy (NaN stays NaN).
#pragma once

#include <bit>
#include <cmath>
#include <cstdint>

namespace rbd {

template <int N>
[[gnu::always_inline]] inline void sincos_array(const double* x, double* s, double* c) noexcept {
  constexpr double kTwoOverPi = 0.63661977236758134308;
  constexpr double kP1 = 1.57079625129699707031e+00;  // pi/2 in three parts (2x Cephes DP1..DP3)
  constexpr double kP2 = 7.54978941586159635335e-08;
  constexpr double kP3 = 5.39030285815811905290e-15;
  bool huge = false;
  for (int i = 0; i < N; ++i) huge |= !(std::fabs(x[i]) <= 1e5);
  if (huge) {
    for (int i = 0; i < N; ++i) ::sincos(x[i], &s[i], &c[i]);
    return;
  }
  for (int i = 0; i < N; ++i) {
    // Round to the nearest integer with the 1.5 * 2^52 trick: the low bits of t's mantissa then hold k
    // in two's complement, so k mod 4 (the quadrant) is t's low two bits.
    const double t = x[i] * kTwoOverPi + 6755399441055744.0;
    const double k = t - 6755399441055744.0;
    const std::int64_t quadrant = std::bit_cast<std::int64_t>(t) & 3;
    const double r = ((x[i] - k * kP1) - k * kP2) - k * kP3;
    const double z = r * r;
    const double ps = ((((( 1.58962301576546568060e-10 * z - 2.50507477628578072866e-08) * z + 2.75573136213857245213e-06) * z -
                         1.98412698295895385996e-04) * z + 8.33333333332211858878e-03) * z - 1.66666666666666307295e-01);
    const double pc = ((((( -1.13585365213876817300e-11 * z + 2.08757008419747316778e-09) * z - 2.75573141792967388112e-07) * z +
                         2.48015872888517045348e-05) * z - 1.38888888888730564116e-03) * z + 4.16666666666665929218e-02);
    const double sr = r + r * z * ps;
    const double cr = 1.0 - 0.5 * z + z * z * pc;
    const bool swap = (quadrant & 1) != 0;
    const double sv = swap ? cr : sr;
    const double cv = swap ? sr : cr;
    s[i] = (quadrant & 2) != 0 ? -sv : sv;
    c[i] = ((quadrant + 1) & 2) != 0 ? -cv : cv;
  }
}

}  // namespace rbd
