// The nearest-point search behind --mask distance and cells (src/core/nearest_points.h) on
// adversarial layouts: all points coincident, one tight cluster, a line, a lattice (every pixel
// centre equidistant to four points), next to uniform points. Each must give the brute-force
// answer (ties to the lower index) and stay within the stated work bound, counted in distance
// evaluations rather than seconds, so the check holds on a loaded machine and under sanitizers:
// rasterizing P pixels of N points evaluates at most kWork * (N + P) * log2(N + P) distances.
// A uniform grid evaluated N * P on the first three (1e5 coincident copies took 32 s for 256^2).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "nearest_points.h"
#include "pdsgen/mask.h"

namespace {

using pdsgen::Boundary;
using pdsgen::PointSet;
using pdsgen::detail::NearestPoints;

// Measured 0.05 (coincident) to 0.47 (lattice); the bound leaves four times that, and is three
// orders of magnitude below N * P here. Building the tree is a sort and median splits:
// O(N log N) by construction.
constexpr double kWork = 2;

PointSet layout(const std::string& name, std::size_t n, double side, Boundary boundary) {
  PointSet points;
  points.dimension = 2;
  points.extent = {side, side, 1.0};
  points.boundary = boundary;
  std::mt19937_64 rng(7);  // the standard's engine: the same numbers everywhere
  const auto uniform = [&](double low, double width) {
    return low + width * static_cast<double>(rng() >> 11) * 0x1.0p-53;
  };
  for (std::size_t i = 0; i < n; ++i) {
    double x = 0, y = 0;
    if (name == "coincident") {
      x = 100.25, y = 50.5;
    } else if (name == "cluster") {
      x = uniform(100, 0.01), y = uniform(50, 0.01);
    } else if (name == "line") {
      x = uniform(0, side), y = 17;
    } else if (name == "lattice") {
      const auto per_row = static_cast<std::size_t>(side);
      x = static_cast<double>(i % per_row), y = static_cast<double>(i / per_row % per_row);
    } else {
      x = uniform(0, side), y = uniform(0, side);
    }
    points.positions.insert(points.positions.end(), {x, y});
    points.times.push_back(0.0);
  }
  return points;
}

// The nearest point by looking at all of them, as NearestPoints defines it.
std::pair<std::size_t, double> brute_force(const PointSet& points, const double* p) {
  std::size_t best = std::numeric_limits<std::size_t>::max();
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < points.size(); ++i) {
    double d2 = 0;
    for (int axis = 0; axis < 2; ++axis) {
      double d = std::abs(p[axis] - points.point(i)[axis]);
      if (points.boundary == Boundary::periodic) d = std::min(d, points.extent[axis] - d);
      d2 += d * d;
    }
    if (d2 < best_d2) best_d2 = d2, best = i;
  }
  return {best, best_d2};
}

}  // namespace

TEST_CASE("nearest points: exact, and O((points + pixels) log) on adversarial layouts", "[masks]") {
  const double side = 256;
  const std::size_t pixels = 256 * 256;
  for (const std::string name : {"uniform", "coincident", "cluster", "line", "lattice"}) {
    for (const Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
      const std::size_t n = name == "lattice" ? pixels : 100000;
      DYNAMIC_SECTION(name << (boundary == Boundary::periodic ? " periodic" : " bounded")) {
        const PointSet points = layout(name, n, side, boundary);
        const NearestPoints tree(points);
        // Every pixel centre, in raster order with the previous answer as the hint (as the
        // rasterizers search); every 97th checked against brute force.
        std::size_t hint = std::numeric_limits<std::size_t>::max();
        std::size_t checked = 0;
        for (std::size_t pixel = 0; pixel < pixels; ++pixel) {
          const double p[2] = {pixel % 256 + 0.5, pixel / 256 + 0.5};
          const auto found = tree.nearest(p, hint);
          hint = found.first;
          if (pixel % 97 == 0) {
            const auto expected = brute_force(points, p);
            INFO("pixel " << pixel);
            CHECK(found.first == expected.first);
            CHECK(found.second == expected.second);
            ++checked;
          }
        }
        CHECK(checked > 600);
        const double total = static_cast<double>(n + pixels);
        const double per_unit =
            static_cast<double>(tree.evaluations()) / (total * std::log2(total));
        std::printf("nearest points, %s: %.2f evaluations per (N + P) log2(N + P)\n", name.c_str(),
                    per_unit);
        CHECK(per_unit < kWork);
      }
    }
  }
}

TEST_CASE("rasterize_distance and rasterize_cells: the grid, and the tree where it gives up",
          "[masks]") {
  // Half the points in a 0.01-wide cluster (the grid's searches there give up), half spread.
  PointSet points = layout("cluster", 1000, 64, Boundary::periodic);
  const PointSet spread = layout("uniform", 100, 64, Boundary::periodic);
  points.positions.insert(points.positions.end(), spread.positions.begin(), spread.positions.end());
  points.times.insert(points.times.end(), spread.times.begin(), spread.times.end());
  for (std::size_t i = 0; i < 2000; i += 2) points.positions[i] -= 90;  // cluster at (10.x, 50.x)
  const std::vector<float> distance = pdsgen::rasterize_distance(points);
  const std::vector<float> cells = pdsgen::rasterize_cells(points, 3);
  const std::vector<float> alone = pdsgen::rasterize_cells(spread, 3);
  std::size_t near_cluster = 0;
  for (std::size_t pixel = 0; pixel < 64 * 64; ++pixel) {
    const double p[2] = {pixel % 64 + 0.5, pixel / 64 + 0.5};
    const auto expected = brute_force(points, p);
    INFO("pixel " << pixel);
    REQUIRE(distance[pixel] == static_cast<float>(std::sqrt(expected.second)));
    // Pixels whose nearest point is a spread one take that point's value, as without the cluster.
    if (expected.first >= 1000) {
      CHECK(cells[pixel] == alone[pixel]);
    } else {
      ++near_cluster;
    }
  }
  CHECK(near_cluster > 10);
}
