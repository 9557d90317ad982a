// plain_log (src/core/plain_log.h), the libm-free logarithm behind the sampler's exponential
// proposal times, and that exponential itself (ProposalStreams::exponential): within 1 ulp of
// the C library's log() over the sampler's whole range, and the Exp(1) law.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

#include "plain_log.h"
#include "proposal_streams.h"

namespace {

// Distance in units in the last place between two finite doubles of the same sign.
std::int64_t ulps(double a, double b) {
  std::int64_t ia, ib;
  std::memcpy(&ia, &a, sizeof a);
  std::memcpy(&ib, &b, sizeof b);
  return ia > ib ? ia - ib : ib - ia;
}

std::int64_t log_ulps(double x) {
  const double mine = pdsgen::detail::plain_log(x), libm = std::log(x);
  if (mine == 0 || libm == 0) return mine == libm ? 0 : 1 << 30;
  if ((mine < 0) != (libm < 0)) return 1 << 30;
  return ulps(std::fabs(mine), std::fabs(libm));
}

}  // namespace

TEST_CASE("plain_log is within 1 ulp of log") {
  using pdsgen::detail::plain_log;
  CHECK(plain_log(1.0) == 0.0);
  std::int64_t worst = 0;
  double worst_x = 0;
  const auto track = [&](double x) {
    const std::int64_t d = log_ulps(x);
    if (d > worst) {
      worst = d;
      worst_x = x;
    }
  };
  // The sampler's arguments, multiples of 2^-53 in (0, 1], and arbitrary normal doubles with
  // every exponent from -1022 to 1023.
  pdsgen::SplitMix64 rng(11);
  for (int i = 0; i < 2000000; ++i) {
    const std::uint64_t bits = rng.next();
    track(static_cast<double>((bits >> 11) + 1) * 0x1.0p-53);
    track(std::ldexp(1.0 + static_cast<double>(bits >> 12) * 0x1.0p-52,
                     static_cast<int>(bits % 2046) - 1022));
  }
  // The ends of the range, the reduction's boundaries sqrt(1/2) and sqrt(2), and next to 1.
  for (double x : {0x1.0p-53, 1 - 0x1.0p-53, 1 + 0x1.0p-52, 0x1.6a09e667f3bccp-1,
                   0x1.6a09e667f3bcdp-1, 0x1.6a09e667f3bcdp+0, 0x1.6a09e667f3bccp+0, 0.5, 2.0,
                   0x1.0p-1022, 0x1.fffffffffffffp+1023}) {
    track(x);
  }
  INFO("worst " << worst << " ulp at x = " << worst_x);
  CHECK(worst <= 1);
}

TEST_CASE("the proposal times' exponential follows the Exp(1) law", "[rng]") {
  // 16 bins of equal Exp(1) probability, edges -log(1 - i/16): chi^2 with 15 degrees of freedom
  // (mean 15, sd sqrt(30)) stays below mean + 6 sd beyond its 1e-6 tail; and the mean (Exp(1)
  // has mean 1 and sd 1; 5 sd of the mean of n draws). A sign or scale error in the reduction
  // (k ln2) fails both by far.
  pdsgen::SplitMix64 rng(7);
  const std::uint64_t n = 1000000;
  const std::size_t bins = 16;
  std::vector<double> edges;
  for (std::size_t i = 1; i < bins; ++i) edges.push_back(-std::log(1.0 - double(i) / bins));
  std::vector<std::uint64_t> counts(bins, 0);
  double sum = 0;
  bool valid = true;
  for (std::uint64_t i = 0; i < n; ++i) {
    const double e = pdsgen::detail::ProposalStreams::exponential(rng);
    valid = valid && e >= 0 && e < 37 && !std::signbit(e);
    sum += e;
    ++counts[static_cast<std::size_t>(std::upper_bound(edges.begin(), edges.end(), e) -
                                      edges.begin())];
  }
  CHECK(valid);
  CHECK(std::fabs(sum / double(n) - 1.0) < 5.0 / std::sqrt(double(n)));
  const double expected = double(n) / bins;
  double chi2 = 0;
  for (const std::uint64_t c : counts) {
    chi2 += (double(c) - expected) * (double(c) - expected) / expected;
  }
  CHECK(chi2 < 15 + 6 * std::sqrt(30.0));
}
