// The geometry of the parts of a cell (src/core/cell_parts.h): which parts of a neighbouring cell
// the variable-density engine's gather walks. A part it skipped that held a point within reach
// would lose a conflict, so the test throws points into parts the way the engine keeps them and
// checks that every one within reach of the visited part lies in a part that parts_near returns.
#include <pdsgen/rng.h>
#include <pdsgen/sampler.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

#include "cell_grid.h"
#include "cell_parts.h"
#include "sampler_model.h"

namespace {

using pdsgen::Boundary;
using pdsgen::SamplerParams;

// A coordinate in part `index` (at `level`) of cell `cell` along an axis, as the engine makes a
// dart's: the part's corner plus u times its side, put into the half-open box as to_box() does.
double coordinate(std::int64_t cell, double side, int index, int level, double u, double extent) {
  const double part = side * std::ldexp(1.0, -level);
  const double origin = static_cast<double>(cell) * side + static_cast<double>(index) * part;
  double x = origin + u * part;
  if (x >= extent) x = std::nextafter(extent, 0.0);
  if (x < 0) x = 0;
  return x;
}

// `skipped_cells`: neighbours that neighbour_gaps2 puts out of reach of the visited part, none
// of which may hold a point within reach.
template <int D>
void check_parts(pdsgen::SplitMix64& rng, Boundary boundary, int& needed, int& skipped,
                 int& skipped_cells) {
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
  std::array<double, D> side, inverse_side, margin;
  for (int a = 0; a < D; ++a) {
    side[a] = grid.side(a);
    inverse_side[a] = 1 / side[a];
    margin[a] = pdsgen::detail::part_margin(side[a], p.extent[a]);
  }
  const int most = D == 2 ? 3 : 2;
  for (int trial = 0; trial < 20; ++trial) {
    const auto m = static_cast<std::int64_t>(rng.uniform() * static_cast<double>(grid.count()));
    const auto im = grid.unflatten(m);
    // The visited part: level 0 to `most`, its box as the engine's run_part() takes it.
    const int level = static_cast<int>(rng.uniform() * (most + 1));
    const auto p_index = static_cast<std::uint32_t>(rng.uniform() * (1u << (D * level)));
    std::array<double, D> part_side, part_lo, origin;
    for (int a = 0; a < D; ++a) {
      part_side[a] = side[a] * std::ldexp(1.0, -level);
      part_lo[a] =
          static_cast<double>(pdsgen::detail::part_index(p_index, level, a)) * part_side[a];
      origin[a] = static_cast<double>(im[a]) * side[a] + part_lo[a];
    }
    double reach = p.radius * (0.05 + 1.2 * rng.uniform());
    // Half the time, the reach that just meets the cells on one side: where rounding decides
    // whether a cell is skipped.
    const int axis = static_cast<int>(rng.uniform() * D);
    const double edge =
        rng.uniform() < 0.5 ? part_lo[axis] : side[axis] - part_lo[axis] - part_side[axis];
    if (rng.uniform() < 0.5 && edge > 0) reach = edge * (1 + 1e-12 * (rng.uniform() - 0.5));
    double gap2_at[D][3];
    pdsgen::detail::neighbour_gaps2<D>(part_lo.data(), part_side.data(), side, margin, gap2_at);
    grid.for_each_neighbour_offset(
        m, im, [&](std::int64_t j, const std::array<double, D>& shift, std::size_t n) {
          const auto ij = grid.unflatten(j);
          const int level_j = 1 + static_cast<int>(rng.uniform() * most);
          double lo[D];
          double cell_gap2 = 0;
          for (int a = 0; a < D; ++a) {
            lo[a] = part_lo[a] - grid.neighbour_offset(n)[a] * side[a];
            cell_gap2 += gap2_at[a][pdsgen::detail::neighbour_side(grid.neighbour_offset(n)[a])];
          }
          // As the engine's gather_part() skips a cell.
          const bool skip_cell = cell_gap2 > 0 && cell_gap2 >= reach * reach * (1 + 1e-9);
          skipped_cells += skip_cell;
          const std::uint64_t near = pdsgen::detail::parts_near<D>(level_j, inverse_side, lo,
                                                                   part_side.data(), reach, margin);
          for (int point = 0; point < 40; ++point) {
            const auto q = static_cast<std::uint32_t>(rng.uniform() * (1u << (D * level_j)));
            double gap2 = 0;
            for (int a = 0; a < D; ++a) {
              // Faces often: where rounding decides.
              const double pick = rng.uniform();
              const double u = pick < 0.15 ? 0.0 : pick < 0.3 ? 1.0 : rng.uniform();
              const int index = static_cast<int>(pdsgen::detail::part_index(q, level_j, a));
              const double x = coordinate(ij[a], side[a], index, level_j, u, p.extent[a]);
              // The image and its gap as the engine's gather_part() computes them.
              const double y = x + shift[a] - origin[a];
              const double gap = std::max(std::max(-y, y - part_side[a]), 0.0);
              gap2 += gap * gap;
            }
            if (gap2 >= reach * reach * (1 + 1e-9)) continue;
            ++needed;
            REQUIRE(((near >> q) & 1) == 1);
            REQUIRE_FALSE(skip_cell);
          }
          for (std::uint32_t q = 0; q < (1u << (D * level_j)); ++q)
            skipped += ((near >> q) & 1) == 0;
        });
  }
}

}  // namespace

TEST_CASE("a neighbour's part or cell that holds a point within reach of a part is never skipped") {
  pdsgen::SplitMix64 rng(2026);
  // The counts must grow: points within reach were tested, and some parts and cells were left
  // out (a test that skipped none would pass the checks trivially).
  int needed = 0, skipped = 0, skipped_cells = 0;
  for (int grid = 0; grid < 200; ++grid) {
    for (const Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
      check_parts<2>(rng, boundary, needed, skipped, skipped_cells);
      check_parts<3>(rng, boundary, needed, skipped, skipped_cells);
    }
  }
  CHECK(needed > 1000);
  CHECK(skipped > 1000);
  CHECK(skipped_cells > 1000);
}

TEST_CASE("parts are numbered x fastest, and a box out of reach of the cell gets none") {
  // Level 2 in 2D: 4 x 4 parts of a unit cell.
  CHECK(pdsgen::detail::part_index(3 + 4 * 2, 2, 0) == 3);
  CHECK(pdsgen::detail::part_index(3 + 4 * 2, 2, 1) == 2);
  const std::array<double, 2> inverse_side{1.0, 1.0}, margin{1e-9, 1e-9};
  const double extent[2] = {0.25, 0.25};
  // The box [0.5, 0.75)^2 with reach 0.1 touches parts 1 to 3 along each axis.
  const double lo[2] = {0.5, 0.5};
  std::uint64_t want = 0;
  for (int y = 1; y <= 3; ++y) {
    for (int x = 1; x <= 3; ++x) want |= std::uint64_t{1} << (x + 4 * y);
  }
  CHECK(pdsgen::detail::parts_near<2>(2, inverse_side, lo, extent, 0.1, margin) == want);
  const double far[2] = {1.5, 0.5};
  CHECK(pdsgen::detail::parts_near<2>(2, inverse_side, far, extent, 0.1, margin) == 0);
}

TEST_CASE("a cell is cut while a part's side stays at least its smallest r, up to 8 per axis") {
  using pdsgen::detail::part_level;
  CHECK(part_level(2, 1.0, 0.51) == 0);  // more than half the side: not cut
  CHECK(part_level(2, 1.0, 0.5) == 1);
  CHECK(part_level(2, 1.0, 0.26) == 1);
  CHECK(part_level(2, 1.0, 0.25) == 2);
  CHECK(part_level(2, 1.0, 0.125) == 3);
  CHECK(part_level(2, 1.0, 1e-6) == 3);  // 8 x 8 parts at most in 2D
  CHECK(part_level(3, 1.0, 0.25) == 2);
  CHECK(part_level(3, 1.0, 0.1) == 3);  // 8 x 8 x 8 in 3D, parts 1.25 r_lo wide
  CHECK(part_level(3, 1.0, 0.125) == 3);
  // Parts of the deepest level kWidestDeepPart3d = 6 times as wide as r_lo or more: a level
  // less, where the parts keep their points by octant.
  CHECK(part_level(3, 1.0, 0.021) == 3);
  CHECK(part_level(3, 1.0, 0.02) == 2);
  CHECK(part_level(3, 1.0, 1e-6) == 2);
  CHECK(pdsgen::detail::deepest_part_level(3, 1.0, 1e-6) == 3);
  CHECK(part_level(2, 1.0, 1e-6) == 3);  // 2D keeps the deepest level: its octants are there
  // Without a map no cell is cut.
  SamplerParams p;
  p.dimension = 2;
  p.radius = 1;
  p.extent = {10, 10, 0};
  CHECK(pdsgen::detail::max_part_level(p) == 0);
}
