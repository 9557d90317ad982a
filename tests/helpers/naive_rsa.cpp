// Naive dart throwing with a uniform grid, the reference process for the statistical tests.
// Deliberately simple: its correctness should be evident from reading it.
#include "reference.h"

#include <algorithm>
#include <cmath>
#include <random>

namespace pdsgen_test {

long double reference_distance2(int dimension, const std::array<double, 3>& extent, bool periodic,
                                const double* a, const double* b) {
  long double sum = 0;
  for (int axis = 0; axis < dimension; ++axis) {
    long double d = static_cast<long double>(a[axis]) - static_cast<long double>(b[axis]);
    if (periodic) {
      const long double length = extent[axis];
      d -= length * std::nearbyint(d / length);
    }
    sum += d * d;
  }
  return sum;
}

double reference_half_ball_volume(int dimension, double radius) {
  const double pi = 3.141592653589793238462643383279502884;
  return dimension == 2 ? pi * radius * radius / 4 : pi * radius * radius * radius / 6;
}

namespace {

// The top 53 bits as a multiple of 2^-53: uniform on [0, 1), exact.
double uniform01(std::mt19937_64& engine) {
  return static_cast<double>(engine() >> 11) * 0x1.0p-53;
}

}  // namespace

NaiveRun naive_rsa(int dimension, const std::array<double, 3>& extent, double radius, bool periodic,
                   double tau_limit, std::uint64_t count_limit, std::uint64_t seed) {
  NaiveRun run = naive_rsa_spacing(
      dimension, extent, radius, radius, [&](const double*) { return radius; }, false, periodic,
      tau_limit, count_limit, seed);
  run.radii.clear();
  return run;
}

NaiveRun naive_rsa_spacing(int dimension, const std::array<double, 3>& extent, double radius,
                           double r_max, const std::function<double(const double*)>& radius_at,
                           bool sum_rule, bool periodic, double tau_limit,
                           std::uint64_t count_limit, std::uint64_t seed) {
  std::mt19937_64 engine(seed);
  // Grid of cells with side >= r_max: every kept dart that conflicts with a point lies in the
  // 3^d block of cells around it (with a wrapped block in a small periodic box a cell may
  // appear twice, which only repeats a test).
  std::array<long, 3> cells{1, 1, 1};
  std::array<double, 3> side{1, 1, 1};
  double volume = 1;
  for (int a = 0; a < dimension; ++a) {
    cells[a] = std::max(1L, static_cast<long>(std::floor(extent[a] / r_max)));
    side[a] = extent[a] / static_cast<double>(cells[a]);
    volume *= extent[a];
  }
  std::vector<std::vector<std::uint32_t>> grid(
      static_cast<std::size_t>(cells[0] * cells[1] * cells[2]));
  // Mean gap between darts in dimensionless time: rate V per unit t, tau = t * v.
  const double gap = reference_half_ball_volume(dimension, radius) / volume;

  NaiveRun run;
  double tau = 0;
  while (run.times.size() < count_limit) {
    tau += -std::log1p(-uniform01(engine)) * gap;
    if (tau > tau_limit) break;
    ++run.darts;
    std::array<double, 3> x{0, 0, 0};
    std::array<long, 3> cell{0, 0, 0};
    for (int a = 0; a < dimension; ++a) {
      x[a] = std::min(uniform01(engine) * extent[a], std::nextafter(extent[a], 0.0));
      cell[a] = std::min(cells[a] - 1, static_cast<long>(x[a] / side[a]));
    }
    const double rx = radius_at(x.data());
    bool free = rx > 0;
    std::array<long, 3> k{};
    const long reach2 = dimension == 3 ? 1 : 0;
    for (k[2] = -reach2; k[2] <= reach2 && free; ++k[2]) {
      for (k[1] = -1; k[1] <= 1 && free; ++k[1]) {
        for (k[0] = -1; k[0] <= 1 && free; ++k[0]) {
          std::size_t flat = 0;
          std::size_t stride = 1;
          bool inside = true;
          for (int a = 0; a < dimension; ++a) {
            long c = cell[a] + k[a];
            if (c < 0 || c >= cells[a]) {
              if (!periodic) inside = false;
              c = (c + cells[a]) % cells[a];
            }
            flat += static_cast<std::size_t>(c) * stride;
            stride *= static_cast<std::size_t>(cells[a]);
          }
          if (!inside) continue;
          for (std::uint32_t p : grid[flat]) {
            const double* q = &run.positions[static_cast<std::size_t>(p) * dimension];
            const long double ry = run.radii[p];
            const long double reach = sum_rule ? (rx + ry) / 2 : std::max<long double>(rx, ry);
            if (reference_distance2(dimension, extent, periodic, x.data(), q) < reach * reach) {
              free = false;
              break;
            }
          }
        }
      }
    }
    if (!free) continue;
    std::size_t flat = 0;
    std::size_t stride = 1;
    for (int a = 0; a < dimension; ++a) {
      flat += static_cast<std::size_t>(cell[a]) * stride;
      stride *= static_cast<std::size_t>(cells[a]);
    }
    grid[flat].push_back(static_cast<std::uint32_t>(run.times.size()));
    for (int a = 0; a < dimension; ++a) run.positions.push_back(x[a]);
    run.times.push_back(tau);
    run.radii.push_back(rx);
  }
  return run;
}

}  // namespace pdsgen_test
