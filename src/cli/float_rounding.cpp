// Pairs closer than R after rounding to float (float_rounding.h).
#include "float_rounding.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <vector>

namespace pdsgen::cli {

std::size_t pairs_closer_as_floats(const PointSet& points, double radius) {
  const int d = points.dimension;
  const bool periodic = points.boundary == Boundary::periodic;
  std::array<long, 3> cells{1, 1, 1};
  for (int axis = 0; axis < d; ++axis) {
    cells[axis] = std::max(1L, static_cast<long>(std::floor(points.extent[axis] / radius)));
  }
  std::vector<double> rounded(points.positions.size());
  for (std::size_t k = 0; k < rounded.size(); ++k) {
    rounded[k] = static_cast<float>(points.positions[k]);
  }
  const auto cell_of = [&](std::size_t i, int axis) {
    const long c = static_cast<long>(rounded[i * d + axis] / points.extent[axis] * cells[axis]);
    return std::clamp(c, 0L, cells[axis] - 1);
  };
  const auto cell_index = [&](const std::array<long, 3>& c) {
    return static_cast<std::size_t>((c[2] * cells[1] + c[1]) * cells[0] + c[0]);
  };
  // Points by cell, in CSR form.
  std::vector<std::size_t> start(static_cast<std::size_t>(cells[0] * cells[1] * cells[2]) + 1, 0);
  std::vector<std::size_t> home(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    home[i] = cell_index({cell_of(i, 0), d > 1 ? cell_of(i, 1) : 0, d > 2 ? cell_of(i, 2) : 0});
    ++start[home[i] + 1];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  std::vector<std::size_t> members(points.size());
  std::vector<std::size_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < points.size(); ++i) members[fill[home[i]]++] = i;

  const double r2 = radius * radius;
  std::size_t close = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::array<long, 3> c{cell_of(i, 0), d > 1 ? cell_of(i, 1) : 0, d > 2 ? cell_of(i, 2) : 0};
    // The neighbouring cells, each once (a grid of one or two cells per axis wraps onto itself).
    std::set<std::size_t> neighbours;
    for (long dz = d > 2 ? -1 : 0; dz <= (d > 2 ? 1 : 0); ++dz) {
      for (long dy = -1; dy <= 1; ++dy) {
        for (long dx = -1; dx <= 1; ++dx) {
          std::array<long, 3> n{c[0] + dx, c[1] + dy, c[2] + dz};
          bool inside = true;
          for (int axis = 0; axis < 3; ++axis) {
            if (n[axis] >= 0 && n[axis] < cells[axis]) continue;
            if (!periodic) inside = false;
            n[axis] = (n[axis] + cells[axis]) % cells[axis];
          }
          if (inside) neighbours.insert(cell_index(n));
        }
      }
    }
    for (const std::size_t cell : neighbours) {
      for (std::size_t k = start[cell]; k < start[cell + 1]; ++k) {
        const std::size_t j = members[k];
        if (j <= i) continue;
        double sum = 0;
        for (int axis = 0; axis < d; ++axis) {
          double gap = std::abs(rounded[i * d + axis] - rounded[j * d + axis]);
          if (periodic) gap = std::min(gap, points.extent[axis] - gap);
          sum += gap * gap;
        }
        close += sum < r2;
      }
    }
  }
  return close;
}

}  // namespace pdsgen::cli
