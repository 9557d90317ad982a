// Test-side references that share no code with the sampler: an independent box distance, the
// ball volume, and naive dart throwing (the process the sampler must reproduce,
// src/core/SAMPLER.md). Tests compare the sampler against these, so nothing here may call into
// src/core.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <vector>

namespace pdsgen_test {

// Squared distance between a and b in a box, in long double. The minimum image is taken by
// subtracting the nearest multiple of the extent (a different formula from the sampler's
// min(d, L - d)), and the extra precision makes this a stricter judge than the sampler's own
// double check: a pair it accepts at exactly R in doubles would still have to be >= R here.
long double reference_distance2(int dimension, const std::array<double, 3>& extent, bool periodic,
                                const double* a, const double* b);

// pi R^2 / 4 (2D) or pi R^3 / 6 (3D): the volume of a ball of radius R/2 (src/core/SAMPLER.md
// units).
double reference_half_ball_volume(int dimension, double radius);

struct NaiveRun {
  std::vector<double> positions;  // kept darts, interleaved, in arrival order
  std::vector<double> times;      // their dimensionless arrival times tau
  std::vector<double> radii;      // naive_rsa_spacing: their radii r(x)
  std::uint64_t darts = 0;        // darts thrown, kept or not
};

// Naive RSA: darts arrive as a Poisson process of rate 1 per unit volume (exponential gaps, so
// the number of darts by time tau is Poisson(tau * V / v)), uniform in the box; a dart is kept
// iff it is at least `radius` from every kept dart. Stops before the first dart later than
// `tau_limit` or right after the `count_limit`-th kept dart, whichever comes first. Uses
// std::mt19937_64 (its output is fixed by the C++ standard) with its own conversions, so the
// reference gives the same numbers with every standard library.
NaiveRun naive_rsa(int dimension, const std::array<double, 3>& extent, double radius, bool periodic,
                   double tau_limit, std::uint64_t count_limit, std::uint64_t seed);

// The same process with a radius per point: radius_at(x) gives r(x), or 0 where no dart may be
// kept (zero density); a dart x is kept iff |x - y| >= max(r(x), r(y)) (sum_rule false) or
// >= (r(x) + r(y)) / 2 (sum_rule true) for every kept y. r_max bounds every r (the grid's
// cells); `radius` only sets the unit of time, as in naive_rsa.
NaiveRun naive_rsa_spacing(int dimension, const std::array<double, 3>& extent, double radius,
                           double r_max, const std::function<double(const double*)>& radius_at,
                           bool sum_rule, bool periodic, double tau_limit,
                           std::uint64_t count_limit, std::uint64_t seed);

}  // namespace pdsgen_test
