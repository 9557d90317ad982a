// The two-ball cover test the sampler uses to drop sub-cells (src/core/cover_geometry.h). It
// must never call a box covered that holds a free point: that would drop free space and bias the
// sampler. Checked on random boxes and ball pairs against dense point sets, plus known cases.
#include <pdsgen/rng.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

#include "cover_geometry.h"

namespace {

template <int D>
bool covered_at(const double* x, const double* a, const double* b) {
  double da = 0, db = 0;
  for (int k = 0; k < D; ++k) {
    da += (x[k] - a[k]) * (x[k] - a[k]);
    db += (x[k] - b[k]) * (x[k] - b[k]);
  }
  return da < 1.0 || db < 1.0;
}

// Every point of a 17^D grid over the box (faces, edges and corners included) and 2000 random
// points are inside A or B. A free region the grid steps over would need to be thinner than a
// 16th of the box, and random boxes put such slivers at every position, so a predicate that
// ignored slivers would be caught across the 4000 trials.
template <int D>
bool densely_covered(const double* lo, const double* hi, const double* a, const double* b,
                     pdsgen::Xoshiro256pp& rng) {
  constexpr int kSteps = 16;
  int index[D] = {};
  for (;;) {
    double x[D];
    for (int k = 0; k < D; ++k) x[k] = lo[k] + (hi[k] - lo[k]) * index[k] / kSteps;
    if (!covered_at<D>(x, a, b)) return false;
    int k = 0;
    while (k < D && ++index[k] > kSteps) index[k++] = 0;
    if (k == D) break;
  }
  for (int n = 0; n < 2000; ++n) {
    double x[D];
    for (int k = 0; k < D; ++k) x[k] = lo[k] + (hi[k] - lo[k]) * rng.uniform();
    if (!covered_at<D>(x, a, b)) return false;
  }
  return true;
}

template <int D>
void check_random_cases() {
  pdsgen::Xoshiro256pp rng(17 + D);
  int said_covered = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    double lo[D], hi[D], a[D], b[D];
    const double size = 0.05 + 0.5 * rng.uniform();
    for (int k = 0; k < D; ++k) {
      lo[k] = rng.uniform();
      hi[k] = lo[k] + size;
      // Centres within about R of the box, so that both covered and uncovered cases are common.
      a[k] = lo[k] + size / 2 + (rng.uniform() - 0.5) * 1.6;
      b[k] = lo[k] + size / 2 + (rng.uniform() - 0.5) * 1.6;
    }
    if (!pdsgen::detail::box_inside_two_balls<D>(lo, hi, a, b, 1.0 - 1e-12)) continue;
    ++said_covered;
    INFO("trial " << trial);
    REQUIRE(densely_covered<D>(lo, hi, a, b, rng));
  }
  // The test would be empty if the predicate never answered yes.
  CHECK(said_covered > 400);
}

// The test written plainly, as it was before the vertices went first: every vertex, then the
// crossings of every edge leaving it upwards. The sampler's version must give the same answer
// (a different one would change the sampler's output, and a "yes" more would be unproven).
template <int D>
bool reference_two_balls(const double* lo, const double* hi, const double* a, const double* b,
                         double limit_a2, double limit_b2) {
  const auto inside_b = [&](const double* x) {
    double d2 = 0;
    for (int k = 0; k < D; ++k) d2 += (x[k] - b[k]) * (x[k] - b[k]);
    return d2 < limit_b2;
  };
  const double slack = 1e-9 * std::sqrt(std::max(limit_a2, limit_b2));
  for (int vertex = 0; vertex < (1 << D); ++vertex) {
    double v[D];
    double to_a2 = 0;
    for (int k = 0; k < D; ++k) {
      v[k] = (vertex >> k) & 1 ? hi[k] : lo[k];
      to_a2 += (v[k] - a[k]) * (v[k] - a[k]);
    }
    if (to_a2 >= limit_a2 && !inside_b(v)) return false;
    for (int axis = 0; axis < D; ++axis) {
      if ((vertex >> axis) & 1) continue;
      const double length = hi[axis] - lo[axis];
      const double along = v[axis] - a[axis];
      const double discriminant = along * along - (to_a2 - limit_a2);
      if (discriminant < 0) continue;
      const double root = std::sqrt(discriminant);
      for (const double s : {-along - root, -along + root}) {
        if (s < -slack || s > length + slack) continue;
        double x[D];
        for (int k = 0; k < D; ++k) x[k] = v[k];
        x[axis] = v[axis] + std::fmin(std::fmax(s, 0.0), length);
        if (!inside_b(x)) return false;
      }
    }
  }
  return true;
}

// Boxes of every size from a 64th of R to R near two balls of radii 1 and 0.8 to 1.2, as in the
// sampler's pair tests: both answers are common, and the two versions agree on every one.
template <int D>
void check_against_reference() {
  pdsgen::Xoshiro256pp rng(101 + D);
  int yes = 0, no = 0;
  for (int trial = 0; trial < 200000; ++trial) {
    double lo[D], hi[D], a[D], b[D];
    const double size = std::ldexp(1.0, -static_cast<int>(rng.uniform() * 7));
    for (int k = 0; k < D; ++k) {
      lo[k] = rng.uniform();
      hi[k] = lo[k] + size;
      a[k] = lo[k] + size / 2 + (rng.uniform() - 0.5) * 1.8;
      b[k] = lo[k] + size / 2 + (rng.uniform() - 0.5) * 1.8;
    }
    const double limit_a2 = 1.0 - 1e-12;
    const double r_b = trial % 2 ? 1.0 : 0.8 + 0.4 * rng.uniform();
    const double limit_b2 = r_b * r_b * (1.0 - 1e-12);
    const bool got = pdsgen::detail::box_inside_two_balls<D>(lo, hi, a, b, limit_a2, limit_b2);
    const bool want = reference_two_balls<D>(lo, hi, a, b, limit_a2, limit_b2);
    INFO("trial " << trial);
    REQUIRE(got == want);
    ++(got ? yes : no);
  }
  CHECK(yes > 1000);
  CHECK(no > 1000);
}

}  // namespace

TEST_CASE("two-ball cover test agrees with the plain enumeration", "[cover]") {
  check_against_reference<2>();
  check_against_reference<3>();
}

TEST_CASE("two-ball cover test never calls a box with a free point covered", "[cover]") {
  check_random_cases<2>();
  check_random_cases<3>();
}

TEST_CASE("two-ball cover test on known cases", "[cover]") {
  const double limit = 1.0 - 1e-12;
  // Unit disks at (0,0) and (1,0) cross at (0.5, 0.866). The box [0.3,0.7] x [0.65,0.75] needs
  // both: its corner (0.7, 0.75) is 1.026 from A's centre and (0.3, 0.75) as far from B's, but
  // its half x <= 0.5 lies within 0.901 of A's centre and the other half within 0.901 of B's.
  const double a2[2] = {0.0, 0.0}, b2[2] = {1.0, 0.0};
  const double lo2[2] = {0.3, 0.65}, hi2[2] = {0.7, 0.75};
  CHECK(pdsgen::detail::box_inside_two_balls<2>(lo2, hi2, a2, b2, limit));
  CHECK_FALSE(pdsgen::detail::box_inside_two_balls<2>(lo2, hi2, a2, a2, limit));
  // A box holding the crossing point: (0.5, 0.95) is 1.07 from both centres, so it is free.
  const double lo2b[2] = {0.4, 0.8}, hi2b[2] = {0.6, 0.95};
  CHECK_FALSE(pdsgen::detail::box_inside_two_balls<2>(lo2b, hi2b, a2, b2, limit));
  // Disks too far apart: the gap between them is free.
  const double far[2] = {2.2, 0.0};
  const double lo2c[2] = {0.9, -0.05}, hi2c[2] = {1.3, 0.05};
  CHECK_FALSE(pdsgen::detail::box_inside_two_balls<2>(lo2c, hi2c, a2, far, limit));
  // 3D, unit balls at (0,0,0) and (1,0,0): [0.3,0.7] x [0.52,0.56]^2 needs both (corner
  // (0.7, 0.52, 0.52) is outside A: 0.49 + 0.5408 > 1; each half is within 0.937 of its ball's
  // centre), while [0.45,0.55] x [0.62,0.7]^2 holds the free point (0.5, 0.62, 0.62).
  const double a3[3] = {0.0, 0.0, 0.0}, b3[3] = {1.0, 0.0, 0.0};
  const double lo3[3] = {0.3, 0.52, 0.52}, hi3[3] = {0.7, 0.56, 0.56};
  CHECK(pdsgen::detail::box_inside_two_balls<3>(lo3, hi3, a3, b3, limit));
  CHECK_FALSE(pdsgen::detail::box_inside_two_balls<3>(lo3, hi3, b3, b3, limit));
  const double lo3b[3] = {0.45, 0.62, 0.62}, hi3b[3] = {0.55, 0.7, 0.7};
  CHECK_FALSE(pdsgen::detail::box_inside_two_balls<3>(lo3b, hi3b, a3, b3, limit));
}
