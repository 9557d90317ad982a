// plain_exp (src/core/plain_exp.h), the libm-free exponential behind the threshold masks'
// kernels: within 2 ulp of the C library's exp() everywhere in its domain, and the same float
// kernel weights, so the masks kept their bytes when it replaced std::exp.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>

#include "plain_exp.h"

namespace {

// Distance in units in the last place between two positive finite doubles.
std::int64_t ulps(double a, double b) {
  std::int64_t ia, ib;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  return ia > ib ? ia - ib : ib - ia;
}

}  // namespace

TEST_CASE("plain_exp is within 2 ulp of exp over [-700, 700]") {
  using pdsgen::detail::plain_exp;
  CHECK(plain_exp(0.0) == 1.0);
  std::int64_t worst = 0;
  double worst_x = 0;
  // 1.4 million arguments, irregularly spaced so that they do not sit on multiples of ln2.
  for (int i = 0; i <= 1400000; ++i) {
    const double x = -700.0 + i * 1.0e-3 * (1.0 + 1.0e-7 * (i % 7));
    if (x > 700) break;
    const std::int64_t d = ulps(plain_exp(x), std::exp(x));
    if (d > worst) {
      worst = d;
      worst_x = x;
    }
  }
  // Near 0 and at the reduction's boundaries +-ln2/2.
  for (double x : {1e-300, -1e-300, 1e-17, -1e-17, 0.34657359027997264, -0.34657359027997264,
                   0.6931471805599453, -0.6931471805599453, -1.0, -8.0, -20.25}) {
    worst = std::max(worst, ulps(plain_exp(x), std::exp(x)));
  }
  INFO("worst " << worst << " ulp at x = " << worst_x);
  CHECK(worst <= 2);
}

TEST_CASE("plain_exp gives the C library's float kernel weights") {
  // The masks' weights: float(e^(-d2 / (2 sigma^2))) for integer squared offsets d2 (2D and 3D,
  // cutoff up to 8 pixels) and kernel widths sigma from 0.5 to 4 in steps of 0.01.
  std::size_t differ = 0, total = 0;
  for (int s = 50; s <= 400; ++s) {
    const double sigma = s / 100.0;
    for (int d2 = 0; d2 <= 64; ++d2) {
      const double x = -d2 / (2 * sigma * sigma);
      differ += static_cast<float>(pdsgen::detail::plain_exp(x)) != static_cast<float>(std::exp(x));
      ++total;
    }
  }
  INFO(differ << " of " << total << " weights differ");
  CHECK(differ == 0);
}
