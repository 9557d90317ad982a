// Internal to the core: e^x from + - * / only, for values that decide an output. glibc chooses
// its exp() by CPU (FMA or not), and the variants may differ in the last bit; IEEE arithmetic
// does not (and -ffp-contract=off keeps it unfused), so this gives the same double on every
// machine.
#pragma once

#include <cassert>

namespace pdsgen::detail {

// e^x for |x| <= 700, within 2 ulp of the exact value (tested against the C library).
inline double plain_exp(double x) {
  assert(x >= -700 && x <= 700);
  // x = k ln2 + r with |r| <= ln2 / 2; ln2 in two parts (Cody & Waite) so that k * kLn2Hi is
  // exact for |k| < 2^11 and r keeps its low bits.
  constexpr double kLn2Hi = 6.93147180369123816490e-01;  // 0x3FE62E42FEE00000
  constexpr double kLn2Lo = 1.90821492927058770002e-10;  // ln2 - kLn2Hi
  constexpr double kInvLn2 = 1.44269504088896338700e+00;
  const double t = x * kInvLn2;
  const int k = static_cast<int>(t < 0 ? t - 0.5 : t + 0.5);
  const double r = (x - k * kLn2Hi) - k * kLn2Lo;
  // Taylor series in Horner form, 1 + r (1 + r/2 (1 + r/3 (...))), to r^17: the remainder
  // |r|^18 / 18! is below 1e-24 for |r| <= 0.35, far under an ulp.
  double sum = 1.0;
  for (int i = 17; i >= 1; --i) sum = 1.0 + sum * r / i;
  // 2^k by repeated doubling or halving: exact in the normal range.
  double scale = 1.0;
  for (int i = 0; i < (k < 0 ? -k : k); ++i) scale *= k < 0 ? 0.5 : 2.0;
  return sum * scale;
}

}  // namespace pdsgen::detail
