// SPDX-License-Identifier: BSD-3-Clause
/// @file
/// exp() of a window of basis-function exponents, in a loop the compiler vectorises (SSE2 is
/// enough) and without the C library's call, errno and special-case paths (EQUATIONS.md, "Window
/// exponential"). For the exponents of the basis functions only: arguments <= 0 (not checked;
/// the largest exponent is subtracted first, or the argument is -h (x - c)^2), finite, and
/// within 2 ulp of std::exp for arguments >= kWindowExpFloor.
#pragma once

#include <cstdint>
#include <cstring>

namespace dmpfield {

/// Arguments below this are raised to it: exp(-708) = 3.3e-308, the smallest normal double's
/// order, which is 0 against the window's largest term (1) to every digit a double holds.
inline constexpr double kWindowExpFloor = -708.0;

namespace detail {

inline double window_exp_one(double y) {
  // exp(y) = 2^n exp(r), n = round(y / ln 2), r = y - n ln 2 in [-ln 2 / 2, ln 2 / 2] (Cody and
  // Waite 1980: ln 2 split in a head with 11 trailing zero bits, so n * head is exact, and a
  // tail). exp(r) by its Taylor series to r^13 (truncation below 5e-18 relative on the range),
  // evaluated by Horner. n is read from the bits of y / ln 2 + 1.5 * 2^52 (round to nearest) and
  // added to the exponent field of exp(r).
  constexpr double kLog2e = 1.4426950408889634;
  constexpr double kLn2Hi = 6.93147180369123816490e-01;  // 0x3FE62E42FEE00000
  constexpr double kLn2Lo = 1.90821492927058770002e-10;  // ln 2 - kLn2Hi
  constexpr double kShift = 6755399441055744.0;          // 1.5 * 2^52
  y = y < kWindowExpFloor ? kWindowExpFloor : y;
  const double shifted = y * kLog2e + kShift;
  const double n = shifted - kShift;
  const double r = (y - n * kLn2Hi) - n * kLn2Lo;
  double p = 1.0 / 6227020800.0;  // 1/13!
  p = p * r + 1.0 / 479001600.0;
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  std::uint64_t bits, scale;
  std::memcpy(&bits, &p, sizeof bits);
  std::memcpy(&scale, &shifted, sizeof scale);
  bits += scale << 52;  // + n in the exponent field (n's low 12 bits are shifted's)
  std::memcpy(&p, &bits, sizeof p);
  return p;
}

}  // namespace detail

/// v[k] = exp(v[k]) for k < count, in place. No allocation, no branch on the values. Where the
/// CPU has AVX2 and FMA (checked once, at load time) four at a time with fused multiply-adds,
/// otherwise window_exp_one's operations one by one; the two differ by at most an ulp.
/// Defined in src/dmp/basis_functions.cpp.
void window_exp(double* v, int count);

}  // namespace dmpfield
