// Statistical tests of the law of pdsgen::sample(): saturation coverage against the literature,
// kinetics theta(tau) and the count rule against naive dart throwing (helpers/naive_rsa.cpp)
// and against src/core/SAMPLER.md. Tagged [statistical]: they need >= 5e5 points per dimension and
// dominate the suite's runtime.
//
// How the bounds are set. Every estimate is a mean over M independent runs with fixed seeds;
// its standard error is s / sqrt(M), with s the sample standard deviation of the per-run
// values (measured, not assumed, so it also covers the finite-box correlations that make
// Var(N) differ from Poisson). Two independent estimates are compared with the combined error
// sqrt(se_1^2 + se_2^2), a reference value with its quoted uncertainty added the same way.
// A test fails beyond 3 combined errors: for a correct sampler that is a 0.3 % event per
// comparison (a little more with M = 40 to 50 estimated variances: ~0.5 %), and the fixed seeds
// make any outcome reproducible. Bounds are never widened to make a run pass.
#include <pdsgen/sampler.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "helpers/estimate.h"
#include "helpers/reference.h"

using pdsgen::Boundary;
using pdsgen::SamplerParams;
using pdsgen::StopRule;
using pdsgen_test::Estimate;
using pdsgen_test::estimate;

namespace {

double box_volume(int dimension, const std::array<double, 3>& extent) {
  double v = 1;
  for (int a = 0; a < dimension; ++a) v *= extent[a];
  return v;
}

// Periodic box with V / v = `units` (v the volume of a ball of radius R/2, R = 1): a square or
// cube, so every side is far above the 6R at which SAMPLER.md puts the finite-size bias of the
// mean below 1e-4.
std::array<double, 3> box_for(int dimension, double units) {
  const double volume = units * pdsgen_test::reference_half_ball_volume(dimension, 1.0);
  const double side = std::pow(volume, 1.0 / dimension);
  return {side, side, dimension == 3 ? side : 0.0};
}

SamplerParams params_for(int dimension, double units, std::uint64_t seed) {
  SamplerParams p;
  p.dimension = dimension;
  p.extent = box_for(dimension, units);
  p.radius = 1;
  p.boundary = Boundary::periodic;
  p.seed = seed;
  // On threads: every count gives the same bytes (test_sampler_threads.cpp), so this also checks
  // the law of the threaded path on large sets, where slabs have private cells and defer walks.
  p.threads = 4;
  return p;
}

double coverage(std::size_t points, int dimension, const std::array<double, 3>& extent) {
  return static_cast<double>(points) * pdsgen_test::reference_half_ball_volume(dimension, 1.0) /
         box_volume(dimension, extent);
}

}  // namespace

TEST_CASE("saturation coverage matches the literature", "[sampler][statistical]") {
  // 50 seeds x ~1.02e4 points > 5e5 points per dimension (src/core/SAMPLER.md: enough for 1e-3
  // relative at 3 sigma). Reference: 0.547070 (2D), 0.38413 (3D), uncertain to ~5e-6 and ~4e-5.
  struct Case {
    int dimension;
    double reference;
    double reference_error;
  };
  for (const Case c : {Case{2, 0.547070, 5e-6}, Case{3, 0.38413, 4e-5}}) {
    const double target_points = 1.02e4;
    const double units = target_points / c.reference;
    std::vector<double> theta;
    std::size_t total = 0;
    for (std::uint64_t seed = 1000; seed < 1050; ++seed) {
      const SamplerParams p = params_for(c.dimension, units, seed);
      const pdsgen::PointSet set = pdsgen::sample(p);
      theta.push_back(coverage(set.size(), c.dimension, p.extent));
      total += set.size();
    }
    const Estimate e = estimate(theta);
    const double sigma = std::hypot(e.se, c.reference_error);
    INFO("dimension " << c.dimension << ": " << total << " points, theta = " << e.mean << " +- "
                      << e.se << " (reference " << c.reference << ")");
    CHECK(total >= 500000);
    CHECK(std::fabs(e.mean - c.reference) <= 3 * sigma);
    // The spread itself: SAMPLER.md measures sigma_theta / theta = 0.24 / sqrt(N). With 50 runs
    // the sample sd is uncertain by 1 / sqrt(2 * 49) = 10 %, so +-50 % is a > 4 sigma window; a
    // sampler with the right mean but the wrong law (too regular, or clumped) fails it.
    const double relative_spread = e.sd / e.mean * std::sqrt(static_cast<double>(total) / 50);
    INFO("relative spread * sqrt(N) = " << relative_spread << " (SAMPLER.md: 0.24)");
    CHECK(relative_spread > 0.24 * 0.5);
    CHECK(relative_spread < 0.24 * 1.5);
  }
}

TEST_CASE("kinetics theta(tau) matches naive dart throwing and SAMPLER.md",
          "[sampler][statistical]") {
  // 40 runs per side and tau in boxes of V / v = 2e4 (2D side 125 R, 3D side 21.9 R), i.e.
  // 1e4 points at saturation per run in 2D.
  struct Case {
    int dimension;
    double tau;
    double measured;  // src/core/SAMPLER.md, "measured, exact RSA"
    double measured_error;
  };
  const std::vector<Case> cases{
      {2, 0.1, 0.08321, 0.00015}, {2, 1, 0.32519, 0.00013}, {2, 10, 0.47394, 0.00013},
      {3, 0.1, 0.07187, 0.00024}, {3, 1, 0.21240, 0.00027}, {3, 10, 0.29845, 0.00020},
  };
  const double units = 2e4;
  const int runs = 40;
  for (const Case& c : cases) {
    std::vector<double> sampled;
    std::vector<double> naive;
    for (int run = 0; run < runs; ++run) {
      SamplerParams p = params_for(c.dimension, units, 2000 + run);
      p.stop = StopRule::time;
      p.time = c.tau;
      sampled.push_back(coverage(pdsgen::sample(p).size(), c.dimension, p.extent));
      const pdsgen_test::NaiveRun ref = pdsgen_test::naive_rsa(
          c.dimension, p.extent, 1.0, true, c.tau, ~std::uint64_t{0}, 9000 + run);
      naive.push_back(coverage(ref.times.size(), c.dimension, p.extent));
    }
    const Estimate s = estimate(sampled);
    const Estimate n = estimate(naive);
    INFO("dimension " << c.dimension << ", tau " << c.tau << ": sampler " << s.mean << " +- "
                      << s.se << ", naive " << n.mean << " +- " << n.se << ", SAMPLER.md "
                      << c.measured << " +- " << c.measured_error);
    CHECK(std::fabs(s.mean - n.mean) <= 3 * std::hypot(s.se, n.se));
    CHECK(std::fabs(s.mean - c.measured) <= 3 * std::hypot(s.se, c.measured_error));
    // The reference itself must agree with the literature, or the comparison proves nothing.
    CHECK(std::fabs(n.mean - c.measured) <= 3 * std::hypot(n.se, c.measured_error));
  }
}

TEST_CASE("count mode: the time of the N-th point has the law of naive dart throwing",
          "[sampler][statistical]") {
  // N is chosen so the N-th acceptance comes near tau = 1. The sampler's count mode and naive
  // dart throwing stopped at N kept darts must give the same distribution of tau_N: compare
  // means, and the spreads (sd of a sample sd ~ sd / sqrt(2 (M - 1)), combined the same way).
  struct Case {
    int dimension;
    double theta_at_1;
  };
  const double units = 2e4;
  const int runs = 40;
  for (const Case c : {Case{2, 0.32519}, Case{3, 0.21240}}) {
    const auto count = static_cast<std::uint64_t>(std::round(c.theta_at_1 * units));
    std::vector<double> sampled;
    std::vector<double> naive;
    for (int run = 0; run < runs; ++run) {
      SamplerParams p = params_for(c.dimension, units, 3000 + run);
      p.stop = StopRule::count;
      p.count = count;
      const pdsgen::PointSet set = pdsgen::sample(p);
      REQUIRE(set.size() == count);
      double last = 0;
      for (double t : set.times) last = std::max(last, t);
      sampled.push_back(last);
      const pdsgen_test::NaiveRun ref =
          pdsgen_test::naive_rsa(c.dimension, p.extent, 1.0, true,
                                 std::numeric_limits<double>::infinity(), count, 7000 + run);
      REQUIRE(ref.times.size() == count);
      naive.push_back(ref.times.back());
    }
    const Estimate s = estimate(sampled);
    const Estimate n = estimate(naive);
    INFO("dimension " << c.dimension << ", N = " << count << ": tau_N sampler " << s.mean << " +- "
                      << s.se << " (sd " << s.sd << "), naive " << n.mean << " +- " << n.se
                      << " (sd " << n.sd << ")");
    CHECK(std::fabs(s.mean - n.mean) <= 3 * std::hypot(s.se, n.se));
    const double sd_error = std::hypot(s.sd, n.sd) / std::sqrt(2.0 * (runs - 1));
    CHECK(std::fabs(s.sd - n.sd) <= 3 * sd_error);
  }
}
