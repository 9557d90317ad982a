// Known answers for the point-set metrics: white noise, lattices (Bragg peaks, exact
// holes), saturated pdsgen sets in 2D and 3D, and the edge cases (coincident points, tiny
// tiles). Statistical bounds are derived next to each check; seeds are fixed.
#include <catch2/catch.hpp>

#include <pdsgen/constants.h>
#include <pdsgen/error.h>
#include <pdsgen/rng.h>
#include <pdsgen/sampler.h>
#include <cmath>

#include "metrics_points.h"

using namespace pdsgen::analyze;

namespace {

Points white_noise(std::size_t n, double side, std::uint64_t seed) {
  pdsgen::Xoshiro256pp rng(seed);
  Points p;
  p.extent = {side, side, 1.0};
  for (std::size_t i = 0; i < 2 * n; ++i) p.positions.push_back(side * rng.uniform());
  return p;
}

Points square_lattice(int n, double a) {
  Points p;
  p.extent = {n * a, n * a, 1.0};
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      p.positions.push_back(x * a);
      p.positions.push_back(y * a);
    }
  return p;
}

double periodogram_at(const PointMetrics& m, int kx, int ky, int kz = 0) {
  const std::size_t w = 2 * m.half_modes[0] + 1, h = 2 * m.half_modes[1] + 1;
  return m
      .periodogram[((kz + m.half_modes[2]) * h + ky + m.half_modes[1]) * w + kx + m.half_modes[0]];
}

Points saturated(int d, double side, double radius, std::uint64_t seed) {
  pdsgen::SamplerParams sp;
  sp.dimension = d;
  sp.extent = {side, side, side};
  sp.radius = radius;
  sp.seed = seed;
  const pdsgen::PointSet set = pdsgen::sample(sp);
  Points p;
  p.dimension = d;
  p.extent = {side, side, d == 3 ? side : 1.0};
  p.positions = set.positions;
  return p;
}

}  // namespace

TEST_CASE("white noise: flat spectrum - g = 1 - close pairs reported", "[points]") {
  const std::size_t n = 20000;
  const double side = 256, radius = 2;
  PointOptions opt;
  opt.radius = radius;
  const PointMetrics m = analyze_points(white_noise(n, side, 11), opt);
  // For iid uniform points, |F(k)|^2 / N at distinct k != +-k' are uncorrelated with mean 1
  // and nearly exponential. spectrum_low averages |k| < 0.25 L / R = 32: about pi 32^2 / 2 =
  // 1608 independent values, so its standard deviation is 1/sqrt(1608) = 0.025; 5 sigma.
  CHECK(std::abs(m.spectrum_low - 1.0) < 0.125);
  // Anisotropy: a ring of exponential values has var / mean^2 = 1, 0 dB; per ring the estimate
  // has relative sd sqrt(8/n), ~0.4 dB for ~1000 values, and ~100 rings are averaged.
  CHECK(std::abs(m.anisotropy) < 0.5);
  CHECK_FALSE(m.maximal);
  // Pairs closer than R: Poisson with mean N(N-1)/2 * pi R^2 / V = 38350, sd 196; 5 sigma.
  const double expected = n * (n - 1.0) / 2 * M_PI * radius * radius / (side * side);
  CHECK(std::abs(double(m.close_pairs) - expected) < 5 * std::sqrt(expected));
  CHECK(m.min_distance < radius);
  // g(r) over 0 < r < 3R: the pooled ratio of observed to expected ordered pairs. Expected
  // unordered pairs N^2/2 * pi (3R)^2 / V = 3.45e5, sd ~ 1/sqrt(3.45e5) = 0.0017 relative;
  // 5 sigma (0.0085), bounded at 0.01.
  double observed = 0, shells = 0;
  for (std::size_t b = 0; b < m.pair_g.size(); ++b) {
    const double r0 = 3 * radius * b / m.pair_g.size(), r1 = 3 * radius * (b + 1) / m.pair_g.size();
    observed += m.pair_g[b] * (r1 * r1 - r0 * r0);
    shells += r1 * r1 - r0 * r0;
  }
  CHECK(std::abs(observed / shells - 1.0) < 0.01);
  // The Voronoi cells tile the torus.
  CHECK(m.voronoi_volume == Approx(side * side).epsilon(1e-10));
}

TEST_CASE("square lattice: Bragg peaks - exact empty balls - psa grid Nyquist", "[points]") {
  const int n = 32;
  const double a = 4;
  for (const SpectrumMethod method : {SpectrumMethod::direct, SpectrumMethod::fft}) {
    PointOptions opt;
    opt.method = method;
    const PointMetrics m = analyze_points(square_lattice(n, a), opt);
    INFO("method " << m.spectrum_method);
    REQUIRE(m.half_modes[0] >= 2 * n);  // default range 2 / a covers the second order
    // At reciprocal-lattice vectors every phase is 1: P = N^2 / N = N; elsewhere the phases
    // cancel exactly (0 up to rounding).
    const double count = double(n) * n;
    CHECK(periodogram_at(m, n, 0) == Approx(count).epsilon(1e-8));
    CHECK(periodogram_at(m, 0, n) == Approx(count).epsilon(1e-8));
    CHECK(periodogram_at(m, n, n) == Approx(count).epsilon(1e-8));
    CHECK(periodogram_at(m, 2 * n, 0) == Approx(count).epsilon(1e-8));
    CHECK(periodogram_at(m, 1, 0) < 1e-8);
    CHECK(periodogram_at(m, 5, 7) < 1e-8);
    CHECK(periodogram_at(m, n - 1, 3) < 1e-8);
    CHECK(m.spectrum_low < 1e-8);
    // The strongest ring holds the first Bragg peak, f = 1/a (bins are 2/L wide).
    CHECK(std::abs(m.spectrum_peak_frequency - 1 / a) <= 2 / (n * a));
    // psa normalises so that the regular grid's effective Nyquist frequency is 1; the last
    // bin below the first peak ends within one bin width (2/L, i.e. 2/n in these units).
    CHECK(m.effective_nyquist <= 1.0);
    CHECK(m.effective_nyquist > 1.0 - 2.0 / n - 1e-12);
    CHECK(m.anisotropy > 10);  // four peaks in a ring of zeros
  }
  const PointMetrics m = analyze_points(square_lattice(n, a));
  CHECK(m.min_distance == Approx(a).epsilon(1e-12));
  CHECK(m.radius == m.min_distance);
  CHECK(m.close_pairs == 0);
  // Voronoi vertices are the square centres, a / sqrt(2) from four points.
  CHECK(m.largest_empty_ball == Approx(a / std::sqrt(2.0)).epsilon(1e-12));
  CHECK(m.maximal);
  CHECK(m.voronoi_volume == Approx(n * a * n * a).epsilon(1e-12));
  CHECK(m.coverage == Approx(M_PI / 4).epsilon(1e-12));
}

TEST_CASE("a lattice with one point removed is not maximal - the hole is exact", "[points]") {
  const int n = 20;
  const double a = 3;
  Points p = square_lattice(n, a);
  const int removed = 7 * n + 12;  // the point at (12 a, 7 a)
  p.positions.erase(p.positions.begin() + 2 * removed, p.positions.begin() + 2 * removed + 2);
  const PointMetrics m = analyze_points(p);
  CHECK(m.radius == Approx(a).epsilon(1e-12));
  // The vacancy is a from its four neighbours: a dart there is exactly R away, so it would
  // be accepted (RSA keeps darts at distance >= R): not maximal.
  CHECK(m.largest_empty_ball == Approx(a).epsilon(1e-12));
  CHECK_FALSE(m.maximal);
  CHECK(m.largest_empty_ball_center[0] == Approx(12 * a).epsilon(1e-12));
  CHECK(m.largest_empty_ball_center[1] == Approx(7 * a).epsilon(1e-12));
  CHECK(m.voronoi_volume == Approx(n * a * n * a).epsilon(1e-12));

  // 3D: a cubic lattice; a vacancy leaves a ball of radius a, the intact lattice sqrt(3) a / 2.
  Points c;
  c.dimension = 3;
  const int k = 6;
  c.extent = {k * a, k * a, k * a};
  for (int z = 0; z < k; ++z)
    for (int y = 0; y < k; ++y)
      for (int x = 0; x < k; ++x)
        if (!(x == 2 && y == 3 && z == 4))
          c.positions.insert(c.positions.end(), {x * a, y * a, z * a});
  const PointMetrics m3 = analyze_points(c);
  CHECK(m3.largest_empty_ball == Approx(a).epsilon(1e-12));
  CHECK_FALSE(m3.maximal);
  CHECK(m3.voronoi_volume == Approx(std::pow(k * a, 3)).epsilon(1e-10));
  c.positions.insert(c.positions.end(), {2 * a, 3 * a, 4 * a});
  const PointMetrics full = analyze_points(c);
  CHECK(full.largest_empty_ball == Approx(std::sqrt(3.0) / 2 * a).epsilon(1e-12));
  CHECK(full.maximal);
}

TEST_CASE("saturated 2D pdsgen set: maximal - blue spectrum - RSA pair correlation", "[points]") {
  const double side = 512, radius = 2;
  PointOptions opt;
  opt.radius = radius;
  const PointMetrics m = analyze_points(saturated(2, side, radius, 3), opt);
  CHECK(m.maximal);
  CHECK(m.largest_empty_ball < radius);
  CHECK(m.min_distance >= radius);
  CHECK(m.close_pairs == 0);
  CHECK(m.voronoi_volume == Approx(side * side).epsilon(1e-10));
  // Coverage: sd 0.24 theta / sqrt(N) = 0.0006 for N = 45700 (src/core/SAMPLER.md); 5 sigma.
  CHECK(std::abs(m.coverage - pdsgen::kSaturationCoverage2d) < 0.003);
  CHECK(std::abs(m.normalized_radius - 0.7767) < 0.002);  // rho ~ sqrt(theta): half the spread
  // SAMPLER.md: plateau ~0.059, peak ~1.76 at f ~ 0.94 / R. Over 8 seeds spectrum_low
  // measured 0.0632 +- 0.0003 here (the window 0 < f < 0.25/R includes the start of the
  // rise), so 0.06 +- 0.008 allows the offset plus > 10 sd. The peak bin's position varies by
  // sd ~0.017 / R between seeds (a broad peak, bins 0.0078 / R wide): 4 sd.
  CHECK(std::abs(m.spectrum_low - 0.06) < 0.008);
  CHECK(std::abs(m.spectrum_peak_frequency * radius - 0.94) < 0.07);
  CHECK(m.spectrum_peak > 1.6);
  CHECK(m.spectrum_peak < 2.0);
  // g(r): zero inside R, the log divergence just above (5.2 at 1.01 R, SAMPLER.md), the
  // first minimum 0.78 near 1.69 R. Bins are R/40: 1 + 1/80 is bin 40.
  for (std::size_t b = 0; b < 40; ++b) CHECK(m.pair_g[b] == 0.0);
  CHECK(m.pair_g[40] > 4.0);
  CHECK(m.pair_g[40] < 6.5);
  const std::size_t at_169 = static_cast<std::size_t>(1.69 * 40);
  CHECK(std::abs(m.pair_g[at_169] - 0.78) < 0.08);
  CHECK(std::abs(m.anisotropy) < 0.5);  // isotropic, as white noise (see above)
}

TEST_CASE("saturated 3D pdsgen set: maximal and blue", "[points]") {
  const double side = 12, radius = 1;
  PointOptions opt;
  opt.radius = radius;
  const PointMetrics m = analyze_points(saturated(3, side, radius, 2), opt);
  CHECK(m.maximal);
  CHECK(m.min_distance >= radius);
  CHECK(m.voronoi_volume == Approx(side * side * side).epsilon(1e-10));
  // sd 0.24 theta / sqrt(1270) = 0.0026; 5 sigma.
  CHECK(std::abs(m.coverage - pdsgen::kSaturationCoverage3d) < 0.013);
  // Measured 0.045 .. 0.068 over 4 seeds (about 90 independent frequencies below 0.25/R);
  // white noise would give 1.
  CHECK(m.spectrum_low < 0.15);
  CHECK(m.spectrum_peak > 1.3);
}

TEST_CASE("removing points from a saturated set opens holes at least R wide", "[points]") {
  Points p = saturated(2, 64, 2, 9);
  PointOptions opt;
  opt.radius = 2;
  REQUIRE(analyze_points(p, opt).maximal);
  p.positions.erase(p.positions.begin(), p.positions.begin() + 2);
  const PointMetrics m = analyze_points(p, opt);
  // The removed point's own position is now >= R from every other point.
  CHECK_FALSE(m.maximal);
  CHECK(m.largest_empty_ball >= 2.0);
}

TEST_CASE("coincident points and tiny tiles", "[points]") {
  Points dup = white_noise(50, 10, 4);
  dup.positions.push_back(dup.positions[0]);
  dup.positions.push_back(dup.positions[1]);
  CHECK_THROWS_AS(analyze_points(dup), pdsgen::Error);  // minimum distance 0, no radius
  PointOptions opt;
  opt.radius = 0.5;
  const PointMetrics m = analyze_points(dup, opt);
  CHECK(m.min_distance == 0.0);
  CHECK(m.close_pairs >= 1);

  // A 2 x 2 lattice in a 2a tile: every neighbour is an image of a point; the search must see
  // each image once.
  const PointMetrics tiny = analyze_points(square_lattice(2, 1.5));
  CHECK(tiny.min_distance == Approx(1.5).epsilon(1e-12));
  CHECK(tiny.largest_empty_ball == Approx(1.5 / std::sqrt(2.0)).epsilon(1e-12));
  CHECK(tiny.voronoi_volume == Approx(9.0).epsilon(1e-12));

  // Coordinates outside the tile are wrapped.
  Points shifted = square_lattice(8, 2.0);
  for (double& x : shifted.positions) x += 16.0 * 3 - 0.5;
  CHECK(analyze_points(shifted).largest_empty_ball == Approx(std::sqrt(2.0)).epsilon(1e-9));
}

TEST_CASE("direct and FFT periodograms agree within 1%", "[points]") {
  // The NUFFT is chosen automatically for large sets; on a small one both paths can run.
  Points p = saturated(2, 96, 2, 5);
  PointOptions direct, fft;
  direct.radius = fft.radius = 2;
  direct.method = SpectrumMethod::direct;
  fft.method = SpectrumMethod::fft;
  const PointMetrics a = analyze_points(p, direct), b = analyze_points(p, fft);
  REQUIRE(a.spectrum_method == "direct");
  REQUIRE(b.spectrum_method == "fft");
  REQUIRE(a.periodogram.size() == b.periodogram.size());
  double worst = 0;
  for (std::size_t i = 0; i < a.periodogram.size(); ++i)
    worst = std::max(worst, std::abs(a.periodogram[i] - b.periodogram[i]));
  CHECK(worst < 1e-6);  // absolute, in units where white noise is 1
  CHECK(b.spectrum_low == Approx(a.spectrum_low).epsilon(0.01));
  CHECK(b.spectrum_peak == Approx(a.spectrum_peak).epsilon(0.01));
  CHECK(b.spectrum_peak_frequency == a.spectrum_peak_frequency);
  CHECK(b.anisotropy == Approx(a.anisotropy).margin(0.01));
}

TEST_CASE("points stored as floats are judged within their rounding", "[points]") {
  // A saturated set and a radius a hair above its minimum distance: one close pair for exact
  // coordinates, none when the coordinates may each be off by more than that hair.
  const Points set = saturated(2, 128, 2, 5);
  PointOptions exact;
  const double min_distance = analyze_points(set, exact).min_distance;
  exact.radius = min_distance + 1e-7;
  const PointMetrics strict = analyze_points(set, exact);
  CHECK(strict.close_pairs >= 1);
  PointOptions rounded = exact;
  rounded.coordinate_error = 1e-7;
  const PointMetrics judged = analyze_points(set, rounded);
  CHECK(judged.close_pairs == 0);
  CHECK(judged.maximal);
  // Beyond the rounding a close pair is still one.
  rounded.radius = min_distance + 1e-3;
  CHECK(analyze_points(set, rounded).close_pairs >= 1);
}
