// sin and cos of many arguments at once (spiral integrals, footprint poses; no libm call, no branches):
// every element goes through the same plain double arithmetic, so compilers vectorize the loop
// (SSE2 .. AVX-512) and a result depends neither on the vector width nor on the host's libm.
// Reduction by pi/2 in three parts (Cody-Waite; the first two have 33 significant bits, so
// k * part is exact for |k| < 2^20) and the Taylor polynomials of sin to degree 17 and cos to
// degree 18 on [-pi/4, pi/4] (truncation below 1e-19). Within 2 ulp of libm (measured) for
// |x| < 1e5 (tested against libm); beyond that the reduction loses accuracy.
#pragma once

#include <bit>
#include <cstdint>

namespace gtos {

inline void SinCosBatch(const double* __restrict x, double* __restrict s, double* __restrict c, int n) {
  constexpr double kTwoOverPi = 0x1.45f306dc9c883p-1;
  constexpr double kPio2a = 0x1.921fb54400000p+0, kPio2b = 0x1.0b4611a600000p-34,
                   kPio2c = 0x1.3198a2e037073p-69;
  constexpr double kRound = 0x1.8p52;  // adding and subtracting it rounds to an integer
  for (int i = 0; i < n; ++i) {
    const double t = x[i] * kTwoOverPi + kRound;
    const double k = t - kRound;
    const std::uint64_t q = std::bit_cast<std::uint64_t>(t);  // low bits: k mod 4
    double r = x[i] - k * kPio2a;
    r = r - k * kPio2b;
    r = r - k * kPio2c;
    const double z = r * r;
    const double ps =
        -0x1.5555555555555p-3 +
        z * (0x1.1111111111111p-7 +
             z * (-0x1.a01a01a01a01ap-13 +
                  z * (0x1.71de3a556c734p-19 +
                       z * (-0x1.ae64567f544e4p-26 +
                            z * (0x1.6124613a86d09p-33 + z * (-0x1.ae7f3e733b81fp-41 + z * 0x1.952c77030ad4ap-49))))));
    const double pc =
        0x1.5555555555555p-5 +
        z * (-0x1.6c16c16c16c17p-10 +
             z * (0x1.a01a01a01a01ap-16 +
                  z * (-0x1.27e4fb7789f5cp-22 +
                       z * (0x1.1eed8eff8d898p-29 +
                            z * (-0x1.93974a8c07c9dp-37 + z * (0x1.ae7f3e733b81fp-45 + z * -0x1.6827863b97d97p-53))))));
    const double sr = r + (r * z) * ps;
    const double cr = (1.0 - 0.5 * z) + (z * z) * pc;
    const bool swap = (q & 1) != 0;
    const double sv = swap ? cr : sr, cv = swap ? sr : cr;
    s[i] = (q & 2) != 0 ? -sv : sv;
    c[i] = ((q + 1) & 2) != 0 ? -cv : cv;
  }
}

}  // namespace gtos
