// Internal to the core: the natural logarithm from + - * / and integer operations only, for
// values that decide an output (the sampler's exponential times). glibc chooses its log() by CPU,
// and the variants may differ in the last bit; IEEE arithmetic does not (and -ffp-contract=off
// keeps it unfused), so this gives the same double on every machine.
#pragma once

#include <cassert>
#include <cstdint>
#include <cstring>

namespace pdsgen::detail {

// log(x) for positive normal x, within 1 ulp of the exact value (tested against the C library).
// The method is the classic one of Cody & Waite and of fdlibm's log, with a plain Taylor series:
// x = 2^k m with m in [sqrt(1/2), sqrt(2)), taken from the bits without a branch; f = m - 1 is
// exact (Sterbenz), and log(1 + f) = 2 atanh(s) with s = f / (2 + f), |s| <= 0.1716. Written as
// f - (f^2/2 - s (f^2/2 + R)), R = sum 2 s^(2j) / (2j + 1), the large term f is exact and the
// series only corrects it.
inline double plain_log(double x) {
  assert(x >= 0x1.0p-1022 && x <= 0x1.fffffffffffffp+1023);
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  // The bits of sqrt(1/2): subtracting them makes the exponent field k, with m's range centred
  // on 1 (a borrow from the exponent field for mantissas below sqrt(2) / 2).
  constexpr std::uint64_t kSqrtHalf = 0x3fe6a09e667f3bcdULL;
  const std::uint64_t shifted = bits - kSqrtHalf;
  // The top 12 bits as a signed number: k, the power of two that leaves m.
  const std::int64_t k = static_cast<std::int64_t>(shifted >> 52) -
                         static_cast<std::int64_t>((shifted >> 63) << 12);
  const std::uint64_t m_bits = bits - (shifted & 0xfff0000000000000ULL);
  double m;
  std::memcpy(&m, &m_bits, sizeof m);
  const double f = m - 1.0;
  const double s = f / (2.0 + f);
  const double z = s * s;
  // R = 2 z / 3 + 2 z^2 / 5 + ... + 2 z^10 / 21 in Horner form (z = s^2 <= 0.0295): the first
  // term left out, s 2 z^11 / 23, is below 6e-19 of the result, far under an ulp.
  constexpr double kTerms[10] = {2.0 / 3,  2.0 / 5,  2.0 / 7,  2.0 / 9,  2.0 / 11,
                                 2.0 / 13, 2.0 / 15, 2.0 / 17, 2.0 / 19, 2.0 / 21};
  // Written out: a loop is left rolled at -O2.
  const double r =
      z * (kTerms[0] +
           z * (kTerms[1] +
                z * (kTerms[2] +
                     z * (kTerms[3] +
                          z * (kTerms[4] +
                               z * (kTerms[5] +
                                    z * (kTerms[6] + z * (kTerms[7] + z * (kTerms[8] +
                                                                           z * kTerms[9])))))))));
  const double half_f2 = 0.5 * f * f;
  // k ln2 in two parts (Cody & Waite): k * kLn2Hi is exact for |k| < 2^11.
  constexpr double kLn2Hi = 6.93147180369123816490e-01;  // 0x3FE62E42FEE00000
  constexpr double kLn2Lo = 1.90821492927058770002e-10;  // ln2 - kLn2Hi
  const double dk = static_cast<double>(k);
  return dk * kLn2Hi + (f - (half_f2 - (s * (half_f2 + r) + dk * kLn2Lo)));
}

}  // namespace pdsgen::detail
