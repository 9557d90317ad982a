// Adversarial layouts for the neighbour searches (a tight cluster beside uniform points,
// coincident copies, a line, a lattice): the figures are exact (checked against brute force on
// small sets) and a large set (20 000 points; 100 000 on a line) takes bounded time, where the grid
// sized for the mean density that the searches replaced took seconds to minutes (its one crowded
// cell was scanned by every point near it). Time bounds hold on a loaded two-core machine; a
// sanitized build omits them.
#include <catch2/catch.hpp>

#include <pdsgen/rng.h>
#include <chrono>
#include <cmath>
#include <ctime>
#include <string>
#include <utility>

#include "metrics_points.h"

using namespace pdsgen::analyze;

namespace {

constexpr double kSide = 512;

// `n` points of the named layout on a kSide tile: "cluster" (half in a box 0.01 wide, half
// uniform), "coincident" (half at one position, half uniform), "line" (on the diagonal, which
// wraps onto itself) or "lattice" (a square grid, every Voronoi vertex cocircular).
Points layout(const std::string& kind, std::size_t n, std::uint64_t seed) {
  pdsgen::Xoshiro256pp rng(seed);
  Points p;
  p.extent = {kSide, kSide, 1.0};
  if (kind == "lattice") {
    const auto k = static_cast<std::size_t>(std::sqrt(static_cast<double>(n)));
    for (std::size_t y = 0; y < k; ++y)
      for (std::size_t x = 0; x < k; ++x) {
        p.positions.push_back(kSide * x / k);
        p.positions.push_back(kSide * y / k);
      }
    return p;
  }
  for (std::size_t i = 0; i < n; ++i) {
    const bool dense = i < n / 2;
    if (kind == "line") {
      const double t = kSide * rng.uniform();
      p.positions.insert(p.positions.end(), {t, t});
    } else if (dense && kind == "cluster") {
      p.positions.push_back(100 + 0.01 * rng.uniform());
      p.positions.push_back(100 + 0.01 * rng.uniform());
    } else if (dense) {
      p.positions.insert(p.positions.end(), {100.0, 100.0});
    } else {
      p.positions.push_back(kSide * rng.uniform());
      p.positions.push_back(kSide * rng.uniform());
    }
  }
  return p;
}

double torus_distance2(const double* a, const double* b) {
  double s = 0;
  for (int x = 0; x < 2; ++x) {
    double u = std::abs(a[x] - b[x]);
    u = std::min(u, kSide - u);
    s += u * u;
  }
  return s;
}

}  // namespace

TEST_CASE("adversarial layouts: exact figures against brute force", "[points]") {
  const double radius = 2;
  for (const std::string kind : {"cluster", "coincident", "line", "lattice"}) {
    CAPTURE(kind);
    const Points p = layout(kind, 1600, 3);
    PointOptions opt;
    opt.radius = radius;
    const PointMetrics m = analyze_points(p, opt);
    const std::size_t n = p.size();
    // Every ordered pair by the minimum image (3R is far below half the tile).
    const int bins = 3 * opt.pair_bins_per_radius;
    std::vector<double> counts(bins, 0.0);
    std::size_t close = 0;
    double nearest2 = 1e300;
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < n; ++j) {
        if (i == j) continue;
        const double r = std::sqrt(torus_distance2(&p.positions[2 * i], &p.positions[2 * j]));
        nearest2 = std::min(nearest2, r * r);
        if (r < radius) ++close;
        if (r < 3 * radius) counts[std::min(bins - 1, static_cast<int>(r / (3 * radius) * bins))]++;
      }
    CHECK(m.close_pairs == close / 2);
    CHECK(m.min_distance == Approx(std::sqrt(nearest2)).epsilon(1e-12));
    const double density = (n - 1.0) / (kSide * kSide);
    for (int b = 0; b < bins; ++b) {
      const double r0 = 3 * radius * b / bins, r1 = 3 * radius * (b + 1) / bins;
      const double expected = counts[b] / (n * density * M_PI * (r1 * r1 - r0 * r0));
      CHECK(m.pair_g[b] == Approx(expected).epsilon(1e-12));
    }
    // The largest empty ball: its centre is that far from the nearest point, and no position
    // of a fine grid is farther from every point.
    const double* c = m.largest_empty_ball_center.data();
    double to_centre2 = 1e300;
    for (std::size_t i = 0; i < n; ++i)
      to_centre2 = std::min(to_centre2, torus_distance2(c, &p.positions[2 * i]));
    CHECK(std::sqrt(to_centre2) == Approx(m.largest_empty_ball).epsilon(1e-9));
    double widest2 = 0;
    for (int y = 0; y < 96; ++y)
      for (int x = 0; x < 96; ++x) {
        const double q[2] = {(x + 0.5) * kSide / 96, (y + 0.5) * kSide / 96};
        double d2 = 1e300;
        for (std::size_t i = 0; i < n; ++i)
          d2 = std::min(d2, torus_distance2(q, &p.positions[2 * i]));
        widest2 = std::max(widest2, d2);
      }
    CHECK(std::sqrt(widest2) <= m.largest_empty_ball * (1 + 1e-12));
    // Coincident copies each count their shared cell; the others tile the torus.
    if (kind != "coincident") CHECK(m.voronoi_volume == Approx(kSide * kSide).epsilon(1e-9));
  }
}

TEST_CASE("adversarial layouts: large sets in bounded time", "[points]") {
  for (const std::string kind : {"cluster", "coincident", "line", "lattice"}) {
    CAPTURE(kind);
    const Points p = layout(kind, 20000, 5);
    PointOptions opt;
    opt.radius = 2;
    const auto start = std::chrono::steady_clock::now();
    const PointMetrics m = analyze_points(p, opt);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    CAPTURE(seconds);
    CHECK(m.points == p.size());
    CHECK_FALSE(m.maximal);
    if (PDSGEN_TIME_BOUNDS) CHECK(seconds < 10);
  }
}

TEST_CASE("adversarial layouts: the Voronoi cells of points on a line take near-linear time",
          "[points]") {
  // Each cell is a strip as long as the tile. Its vertex balls are tangent to the line, and the
  // axis-aligned boxes of the tree's segments of the diagonal bulge into them: searched by those
  // boxes alone, about sqrt(n) leaves per cell: n^1.5 in all. The bounds are CPU seconds (the
  // search runs on one thread), about ten times what a quiet machine takes and a quarter or
  // less of what the n^1.5 search took.
  for (const auto& [n, bound] : {std::pair<std::size_t, double>{20000, 1.0}, {100000, 5.0}}) {
    CAPTURE(n);
    const Points p = layout("line", n, 5);
    std::array<double, 3> centre{};
    double volume = 0;
    const std::clock_t start = std::clock();
    const double ball = largest_empty_ball(p, &centre, nullptr, &volume);
    const double seconds = static_cast<double>(std::clock() - start) / CLOCKS_PER_SEC;
    CAPTURE(seconds);
    // The widest gap is between the diagonal and its images: half their distance, kSide / 8^0.5.
    CHECK(ball == Approx(kSide / std::sqrt(8.0)).epsilon(1e-3));
    CHECK(volume == Approx(kSide * kSide).epsilon(1e-9));
    if (PDSGEN_TIME_BOUNDS) CHECK(seconds < bound);
  }
}
