// The bins of a cell's points that the sampler keeps with a spacing map (src/core/cell_grid.h):
// a visit skips a neighbour's bin when the bin's gap to the cell is beyond reach, so the gap must
// never exceed that of an image of any point the bin can hold, or a visit would miss a point it
// must test and bias the sampler. Checked on random grids (tiny periodic ones, where a cell is
// its own neighbour, included) with points anywhere in their cells, faces and corners included.
#include <pdsgen/rng.h>
#include <pdsgen/sampler.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "cell_grid.h"

namespace {

using pdsgen::Boundary;
using pdsgen::SamplerParams;

// A coordinate of cell index c on an axis of cells of this side, at fraction u of the cell (0 and
// 1 are the faces), rounded into the half-open box as the sampler returns points.
double coordinate(std::int64_t c, double side, double u, double extent) {
  const double x = static_cast<double>(c) * side + u * side;
  return std::min(x, std::nextafter(extent, 0.0));
}

template <int D>
void check_bins(pdsgen::SplitMix64& rng, Boundary boundary, int k, int& positive) {
  SamplerParams p;
  p.dimension = D;
  p.radius = 0.5 + 2 * rng.uniform();
  p.boundary = boundary;
  for (int a = 0; a < D; ++a) {
    // 1 to 6 cells per axis, some boxes far from the origin in size (larger rounding).
    const double cells = 1 + std::floor(6 * rng.uniform());
    p.extent[a] = p.radius * (cells + 0.99 * rng.uniform()) * (rng.uniform() < 0.2 ? 1e3 : 1);
  }
  const pdsgen::detail::CellGrid<D> grid(p);
  std::size_t bins = 1;
  for (int a = 0; a < D; ++a) bins *= static_cast<std::size_t>(k);
  const std::vector<double> gaps = grid.bin_gaps2(k);
  REQUIRE(gaps.size() == grid.neighbours() * bins);
  for (const double g : gaps) positive += g > 0;
  for (int trial = 0; trial < 20; ++trial) {
    const auto m = static_cast<std::int64_t>(rng.uniform() * static_cast<double>(grid.count()));
    const auto im = grid.unflatten(m);
    grid.for_each_neighbour_offset(
        m, im, [&](std::int64_t j, const std::array<double, D>& shift, std::size_t n) {
          const auto ij = grid.unflatten(j);
          for (int point = 0; point < 50; ++point) {
            std::array<double, D> x;
            for (int a = 0; a < D; ++a) {
              // Faces and bin boundaries often: where rounding decides the bin.
              const double pick = rng.uniform();
              const double u = pick < 0.1   ? 0.0
                               : pick < 0.2 ? 1.0
                               : pick < 0.4 ? std::floor(rng.uniform() * k) / k
                                            : rng.uniform();
              x[a] = coordinate(ij[a], grid.side(a), u, p.extent[a]);
            }
            const std::size_t bin = grid.bin_of(ij, x.data(), k);
            REQUIRE(bin < bins);
            // The image and its gap as the sampler's gather() computes them.
            double gap2 = 0;
            for (int a = 0; a < D; ++a) {
              const double y = x[a] + shift[a] - static_cast<double>(im[a]) * grid.side(a);
              const double gap = std::max(std::max(-y, y - grid.side(a)), 0.0);
              gap2 += gap * gap;
            }
            REQUIRE(gap2 >= gaps[n * bins + bin]);
          }
        });
  }
}

}  // namespace

TEST_CASE("a neighbour's bin is never nearer to a cell than its points' images") {
  pdsgen::SplitMix64 rng(2024);
  int positive = 0;  // bins with a gap: the test would catch a table of zeros passing trivially
  for (int grid = 0; grid < 200; ++grid) {
    for (const Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
      for (const int k : {2, 3, 4}) {
        check_bins<2>(rng, boundary, k, positive);
        check_bins<3>(rng, boundary, k, positive);
      }
    }
  }
  CHECK(positive > 0);
}

TEST_CASE("a point's bin is the box of the cell it lies in") {
  SamplerParams p;
  p.dimension = 2;
  p.radius = 1;
  p.extent = {8, 8, 0};
  const pdsgen::detail::CellGrid<2> grid(p);  // 8 x 8 cells of side 1
  const std::array<std::int64_t, 2> cell{3, 5};
  const double inside[2] = {3.8, 5.3};  // bin (3, 1) of 4 x 4
  CHECK(grid.bin_of(cell, inside, 4) == 3 + 4 * 1);
  const double corner[2] = {3.0, 5.0};
  CHECK(grid.bin_of(cell, corner, 4) == 0);
  const double far_face[2] = {4.0, 6.0};  // the cell's far faces (rounding) stay in its last bin
  CHECK(grid.bin_of(cell, far_face, 2) == 3);
}
