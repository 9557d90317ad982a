// The most points a grid cell can hold (detail::max_points_per_cell, src/core/sampler_params.cpp)
// and a cell's neighbourhood (detail::max_images): the sampler sizes a visit's buffers by them,
// so no cell or neighbourhood may ever hold more. In 2D they come from a packing inequality;
// checked here against dense lattice packings placed in cells and neighbourhoods of every side
// the grid makes, and against the cells and neighbourhoods of sampled sets.
#include <pdsgen/sampler.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "sampler_model.h"

namespace {

using pdsgen::Boundary;
using pdsgen::SamplerParams;

// A 2D box of one cell of this side (R = 1): as many cells per axis as the grid makes, so the
// cell's side is `side` for sides from 1 to 2 (and below 1, where the box is one cell).
SamplerParams one_cell(double side) {
  SamplerParams p;
  p.dimension = 2;
  p.radius = 1;
  p.extent = {side, side, 1};
  p.boundary = Boundary::bounded;
  return p;
}

// The most points of a lattice (rows `row` apart, each shifted by `shift` from the one before,
// points 1 apart in a row) that fit in the closed square [0, side]^2, over a grid of offsets.
int lattice_points(double side, double row, double shift) {
  int most = 0;
  for (int i = 0; i < 40; ++i) {
    for (int j = 0; j < 40; ++j) {
      const double x0 = i / 40.0;
      const double y0 = j / 40.0 * row;
      int count = 0;
      for (int r = 0; y0 + r * row <= side; ++r) {
        double x = x0 + std::fmod(r * shift, 1.0);
        if (x >= 1) x -= 1;
        for (; x <= side; x += 1) ++count;
      }
      most = std::max(most, count);
    }
  }
  return most;
}

// The most points of the face-centred cubic lattice at spacing 1 (the densest packing) that fit
// in the closed cube [0, side]^3, over a grid of offsets.
int fcc_points(double side) {
  const double a = std::sqrt(2.0);  // the cubic cell's edge
  const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  const int cells = static_cast<int>(side / a) + 2;
  int most = 0;
  for (int offset = 0; offset < 6 * 6 * 6; ++offset) {
    const double shift[3] = {offset % 6 / 6.0 * a, offset / 6 % 6 / 6.0 * a, offset / 36 / 6.0 * a};
    int count = 0;
    for (int x = -1; x < cells; ++x) {
      for (int y = -1; y < cells; ++y) {
        for (int z = -1; z < cells; ++z) {
          for (const auto& b : basis) {
            const double q[3] = {(x + b[0]) * a + shift[0], (y + b[1]) * a + shift[1],
                                 (z + b[2]) * a + shift[2]};
            bool in = true;
            for (const double c : q) in = in && c >= 0 && c <= side;
            count += in;
          }
        }
      }
    }
    most = std::max(most, count);
  }
  return most;
}

// The most points of a sampled set in one cell's neighbourhood (3^d cells, wrapped when
// periodic), the grid as the sampler makes it.
int most_in_neighbourhood(const pdsgen::PointSet& set, const SamplerParams& p) {
  const int d = p.dimension;
  std::int64_t cells[3] = {1, 1, 1};
  double side[3] = {1, 1, 1};
  for (int a = 0; a < d; ++a) {
    cells[a] = static_cast<std::int64_t>(pdsgen::detail::cells_per_axis(p.extent[a], p.radius));
    side[a] = p.extent[a] / static_cast<double>(cells[a]);
  }
  const auto flat = [&](const std::int64_t* at) {
    return (at[2] * cells[1] + at[1]) * cells[0] + at[0];
  };
  std::vector<int> per_cell(static_cast<std::size_t>(cells[0] * cells[1] * cells[2]), 0);
  for (std::size_t n = 0; n < set.size(); ++n) {
    std::int64_t at[3] = {0, 0, 0};
    for (int a = 0; a < d; ++a) {
      const double c = std::floor(set.positions[d * n + a] / side[a]);
      at[a] = static_cast<std::int64_t>(std::min(std::max(c, 0.0), cells[a] - 1.0));
    }
    ++per_cell[static_cast<std::size_t>(flat(at))];
  }
  int most = 0;
  for (std::int64_t m = 0; m < cells[0] * cells[1] * cells[2]; ++m) {
    const std::int64_t centre[3] = {m % cells[0], m / cells[0] % cells[1], m / cells[0] / cells[1]};
    int count = 0;
    for (int k = 0; k < (d == 3 ? 27 : 9); ++k) {
      const int offset[3] = {k % 3 - 1, k / 3 % 3 - 1, k / 9 - 1};
      std::int64_t at[3] = {0, 0, 0};
      bool inside = true;
      for (int a = 0; a < d; ++a) {
        at[a] = centre[a] + offset[a];
        if (p.boundary == Boundary::periodic) at[a] = (at[a] + cells[a]) % cells[a];
        inside = inside && at[a] >= 0 && at[a] < cells[a];
      }
      if (inside) count += per_cell[static_cast<std::size_t>(flat(at))];
    }
    most = std::max(most, count);
  }
  return most;
}

}  // namespace

TEST_CASE("a 2D cell's point bound holds dense packings in cells of every side") {
  for (double side = 0.3; side < 2; side += 0.01) {
    INFO("side " << side);
    const double bound = pdsgen::detail::max_points_per_cell(one_cell(side));
    // The square lattice, and the hexagonal one (rows sqrt(3)/2 apart, shifted by half), the
    // densest packing, both at spacing 1: points at distances of at least R.
    REQUIRE(bound >= lattice_points(side, 1, 0));
    REQUIRE(bound >= lattice_points(side, std::sqrt(3.0) / 2, 0.5));
  }
  // Tight at side R (its 4 corners), and tighter than the disjoint balls' bound (6, 8 and 12).
  CHECK(pdsgen::detail::max_points_per_cell(one_cell(1)) == 4);
  CHECK(pdsgen::detail::max_points_per_cell(one_cell(1.5)) == 6);
  CHECK(pdsgen::detail::max_points_per_cell(one_cell(1.999)) == 9);
}

TEST_CASE("no cell of a sampled 2D set holds more points than the bound") {
  // Boxes whose cells' sides run from R to almost 2R, bounded and (from 2R) periodic.
  const double extents[] = {1.3, 1.75, 1.97, 3.9, 5.7, 7.95, 12.4, 30.3};
  int most_seen = 0;
  for (const double extent : extents) {
    for (const Boundary boundary : {Boundary::bounded, Boundary::periodic}) {
      if (boundary == Boundary::periodic && extent <= 2) continue;  // a ball would meet its image
      SamplerParams p = one_cell(extent);
      p.boundary = boundary;
      const double cells = pdsgen::detail::cells_per_axis(extent, 1);
      const double side = extent / cells;
      const double bound = pdsgen::detail::max_points_per_cell(p);
      for (std::uint64_t seed = 1; seed <= 40; ++seed) {
        p.seed = seed;
        const pdsgen::PointSet set = pdsgen::sample(p);
        std::map<std::int64_t, int> per_cell;
        for (std::size_t n = 0; n < set.size(); ++n) {
          std::int64_t cell[2];
          for (int a = 0; a < 2; ++a) {
            const double c = std::floor(set.positions[2 * n + a] / side);
            cell[a] = static_cast<std::int64_t>(std::min(std::max(c, 0.0), cells - 1));
          }
          const int count = ++per_cell[cell[1] * static_cast<std::int64_t>(cells) + cell[0]];
          most_seen = std::max(most_seen, count);
          INFO("extent " << extent << ", seed " << seed);
          REQUIRE(count <= bound);
        }
      }
    }
  }
  // The sets are dense enough that some cells come near the bound.
  CHECK(most_seen >= 4);
}

TEST_CASE("a gather's image bound holds dense packings and sampled neighbourhoods") {
  // detail::max_images bounds the points of a cell and its neighbours as one box of 3^d cells
  // (a worker's buffers are sized by it): the densest lattice packings at spacing R must fit in
  // that box under it, for the cell sides the grid makes (R to 2R).
  for (double extent = 3.0; extent < 40; extent *= 1.07) {
    const SamplerParams p2 = one_cell(extent);
    SamplerParams p3 = p2;
    p3.dimension = 3;
    p3.extent = {extent, extent, extent};
    const double side = extent / pdsgen::detail::cells_per_axis(extent, 1);
    INFO("extent " << extent << ", side " << side);
    REQUIRE(pdsgen::detail::max_images(p2) >= lattice_points(3 * side, std::sqrt(3.0) / 2, 0.5));
    REQUIRE(pdsgen::detail::max_images(p2) >= lattice_points(3 * side, 1, 0));
    REQUIRE(pdsgen::detail::max_images(p3) >= fcc_points(3 * side));
  }
  // One box against 3^d cells bounded one by one: under a third of it in 3D, cells of side R.
  SamplerParams cube = one_cell(30);
  cube.dimension = 3;
  cube.extent = {30, 30, 30};
  CHECK(pdsgen::detail::max_images(cube) < 9 * pdsgen::detail::max_points_per_cell(cube));
  // Sampled sets, bounded and periodic, 2D and 3D (a periodic box of 3 cells per axis wraps
  // its neighbourhoods onto the whole box).
  for (const int d : {2, 3}) {
    for (const Boundary boundary : {Boundary::bounded, Boundary::periodic}) {
      for (const double extent : {3.3, 5.9, d == 2 ? 25.7 : 9.4}) {
        SamplerParams p = one_cell(extent);
        p.dimension = d;
        p.extent = {extent, extent, extent};
        p.boundary = boundary;
        const double bound = pdsgen::detail::max_images(p);
        for (std::uint64_t seed = 1; seed <= 10; ++seed) {
          p.seed = seed;
          INFO("dimension " << d << ", extent " << extent << ", seed " << seed);
          REQUIRE(most_in_neighbourhood(pdsgen::sample(p), p) < bound);
        }
      }
    }
  }
}

TEST_CASE("a call's scope holds a map's bounds for that call only") {
  // detail::SpacingBoundsScope: inside it, spacing_bounds() of the same map returns what it
  // held; for another radius it reads the map itself; after it, a changed map is read anew (a
  // stale hold would size the grid for the old map).
  auto map = std::make_shared<pdsgen::SpacingMap>();
  map->kind = pdsgen::SpacingKind::density;
  map->size = {4, 4, 1};
  map->values.assign(16, 1.0f);
  map->values[5] = 4.0f;   // r = R / 2 there
  map->values[6] = 0.25f;  // r = 2 R there
  SamplerParams p;
  p.dimension = 2;
  p.radius = 1;
  p.extent = {20, 20, 1};
  p.spacing = map;
  const pdsgen::detail::SpacingBounds alone = pdsgen::detail::spacing_bounds(p);
  CHECK(alone.r_min == 0.5);
  CHECK(alone.r_max == 2);
  {
    const pdsgen::detail::SpacingBoundsScope scope(p);
    const pdsgen::detail::SpacingBounds held = pdsgen::detail::spacing_bounds(p);
    CHECK(held.r_min == alone.r_min);
    CHECK(held.r_max == alone.r_max);
    CHECK(held.uniform == alone.uniform);
    SamplerParams other = p;
    other.radius = 2;
    CHECK(pdsgen::detail::spacing_bounds(other).r_min == 1);
    {
      const pdsgen::detail::SpacingBoundsScope inner(other);
      CHECK(pdsgen::detail::spacing_bounds(other).r_max == 4);
    }
    CHECK(pdsgen::detail::spacing_bounds(p).r_max == 2);  // the outer hold again
  }
  map->values[5] = 16.0f;  // r = R / 4 there
  CHECK(pdsgen::detail::spacing_bounds(p).r_min == 0.25);
}
