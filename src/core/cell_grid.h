// Internal to the core: the sampler's grid of cells over a periodic or bounded box, and the
// neighbourhood of a cell (every cell that can hold a point within R of it, R the largest radius),
// with the shifts that bring a neighbour's points next to the cell across the periodic seams.
#pragma once

#include <pdsgen/sampler.h>

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <vector>

#include "sampler_model.h"

namespace pdsgen::detail {

template <int D>
class CellGrid {
 public:
  using Index = std::array<std::int64_t, D>;

  // Cells sized for the largest radius (with a map, its largest r): every point that can
  // conflict with a point of a cell lies in its neighbourhood.
  CellGrid(const SamplerParams& params) {
    const double radius = cell_radius(params);
    std::uint64_t cells = 1;
    for (int a = 0; a < D; ++a) {
      cells_[a] = static_cast<std::int64_t>(cells_per_axis(params.extent[a], radius));
      extent_[a] = params.extent[a];
      side_[a] = extent_[a] / static_cast<double>(cells_[a]);
      stride_[a] = static_cast<std::int64_t>(cells);
      cells *= static_cast<std::uint64_t>(cells_[a]);
      cell_volume_ *= side_[a];
      reach_[a] = static_cast<int>(std::ceil(radius / side_[a]));
    }
    count_ = cells;
    for (int a = 0; a < D; ++a) {
      inner_[a] = static_cast<std::uint64_t>(std::max<std::int64_t>(cells_[a] - 2 * reach_[a], 0));
    }
    periodic_ = params.boundary == Boundary::periodic;
    build_offsets(radius * radius);
    build_wrap_tables();
    bool one_cell = offsets_.size() == kAdjacent;
    for (int a = 0; a < D; ++a) one_cell = one_cell && reach_[a] == 1;
    adjacent_only_ = one_cell;
  }

  // The 3^D - 1 cells adjacent to a cell.
  static constexpr std::size_t kAdjacent = D == 2 ? 8 : 26;
  // Whether every neighbourhood is the adjacent cells: it reaches one cell along every axis
  // (only tiny boxes, whose cells are narrower than R, reach further).
  bool adjacent_only() const { return adjacent_only_; }

  std::uint64_t count() const { return count_; }
  double side(int axis) const { return side_[axis]; }
  double cell_volume() const { return cell_volume_; }
  // Neighbours of an interior cell: the size of every neighbourhood at most.
  std::size_t neighbours() const { return offsets_.size(); }

  // The next multi-index in flat (x fastest) order.
  void advance(Index& index) const {
    for (int a = 0; a < D; ++a) {
      if (++index[a] < cells_[a]) return;
      index[a] = 0;
    }
  }

  Index unflatten(std::int64_t c) const {
    Index i;
    for (int a = 0; a < D; ++a) {
      i[a] = c % cells_[a];
      c /= cells_[a];
    }
    return i;
  }

  // A cell whose neighbourhood needs no wrapping: its neighbours are c + flat_offsets().
  bool interior(const Index& i) const {
    // reach <= i < cells - reach as one unsigned comparison per axis.
    bool inside = true;
    for (int a = 0; a < D; ++a) {
      inside = inside && static_cast<std::uint64_t>(i[a] - reach_[a]) < inner_[a];
    }
    return inside;
  }
  const std::vector<std::int64_t>& flat_offsets() const { return flat_offsets_; }

  // The slowest axis's layers (rows in 2D, planes in 3D): cells per layer, and the layers a
  // neighbourhood reaches on either side.
  std::int64_t layer_cells() const { return stride_[D - 1]; }
  std::int64_t layer_reach() const { return reach_[D - 1]; }

  // Calls visit(cell, image_shift) for every neighbour of the cell c at multi-index i; the shift
  // (a multiple of the extents) maps the neighbour's coordinates to the image next to i.
  template <typename Visit>
  void for_each_neighbour(std::int64_t c, const Index& i, Visit&& visit) const {
    static const std::array<double, D> kNoShift{};
    if (interior(i)) {
      for (std::int64_t delta : flat_offsets_) visit(c + delta, kNoShift);
      return;
    }
    for (const auto& k : offsets_) {
      std::int64_t j = 0;
      std::array<double, D> shift;
      for (int a = 0; a < D; ++a) {
        const std::size_t e = static_cast<std::size_t>(i[a] + k[a] + reach_[a]);
        j += wrap_at_[a][e];
        shift[a] = wrap_shift_[a][e];
      }
      assert(j < 0 || static_cast<std::uint64_t>(j) < count_);
      if (j >= 0) visit(j, shift);
    }
  }

  // As for_each_neighbour, with a third argument: the neighbour's index n in the list of
  // offsets, whether or not the neighbourhood wraps. A copy rather than what for_each_neighbour
  // calls: passing n there costs the uniform engine 0.7 % (2D) and 1.1 % (3D) more instructions.
  template <typename Visit>
  void for_each_neighbour_offset(std::int64_t c, const Index& i, Visit&& visit) const {
    static const std::array<double, D> kNoShift{};
    if (interior(i)) {
      for (std::size_t n = 0; n < flat_offsets_.size(); ++n) {
        visit(c + flat_offsets_[n], kNoShift, n);
      }
      return;
    }
    for (std::size_t n = 0; n < offsets_.size(); ++n) {
      std::int64_t j = 0;
      std::array<double, D> shift;
      for (int a = 0; a < D; ++a) {
        const std::size_t e = static_cast<std::size_t>(i[a] + offsets_[n][a] + reach_[a]);
        j += wrap_at_[a][e];
        shift[a] = wrap_shift_[a][e];
      }
      assert(j < 0 || static_cast<std::uint64_t>(j) < count_);
      if (j >= 0) visit(j, shift, n);
    }
  }

  // For a cell whose neighbourhood wraps or crosses the box, where every neighbourhood is the
  // adjacent cells (adjacent_only()): calls visit(cell) for each neighbour inside the box, from
  // each axis's three wrapped shares looked up once. Returns false, visiting none, for any other
  // neighbourhood.
  template <typename Visit>
  bool for_each_adjacent_wrapped(const Index& i, Visit&& visit) const {
    if (!adjacent_only_) return false;
    std::int64_t share[D][3];
    for (int a = 0; a < D; ++a) {
      // Entries i .. i + 2 of the wrap tables are coordinates i - 1 .. i + 1.
      for (int e = 0; e < 3; ++e) share[a][e] = wrap_at_[a][static_cast<std::size_t>(i[a] + e)];
    }
    const int planes = D == 3 ? 3 : 1;
    for (int z = 0; z < planes; ++z) {
      const std::int64_t at_z = D == 3 ? share[D - 1][z] : 0;
      for (int y = 0; y < 3; ++y) {
        for (int x = 0; x < 3; ++x) {
          if (x == 1 && y == 1 && (D == 2 || z == 1)) continue;
          const std::int64_t j = at_z + share[1][y] + share[0][x];
          if (j >= 0) visit(j);
        }
      }
    }
    return true;
  }

  // The offset (in cells, per axis) of neighbour n of for_each_neighbour_offset.
  const std::array<int, D>& neighbour_offset(std::size_t n) const { return offsets_[n]; }

 private:
  // Neighbour offsets: every cell offset whose box can hold a point within R of the cell.
  void build_offsets(double radius2) {
    std::array<int, D> k;
    for (int a = 0; a < D; ++a) k[a] = -reach_[a];
    for (;;) {
      double gap2 = 0;
      bool zero = true;
      for (int a = 0; a < D; ++a) {
        const double gap = std::max(0, std::abs(k[a]) - 1) * side_[a];
        gap2 += gap * gap;
        zero = zero && k[a] == 0;
      }
      if (!zero && gap2 < radius2) {
        offsets_.push_back(k);
        std::int64_t delta = 0;
        for (int a = 0; a < D; ++a) delta += k[a] * stride_[a];
        flat_offsets_.push_back(delta);
      }
      int a = 0;
      while (a < D && ++k[a] > reach_[a]) {
        k[a] = -reach_[a];
        ++a;
      }
      if (a == D) break;
    }
  }

  // Per axis, for coordinates -reach .. n + reach - 1 (offset by reach): the cell they wrap to,
  // as its share of the flat index (kOutside beyond a bounded box), and the shift that maps that
  // cell's points next to them.
  void build_wrap_tables() {
    for (int a = 0; a < D; ++a) {
      for (std::int64_t x = -reach_[a]; x < cells_[a] + reach_[a]; ++x) {
        const std::int64_t wraps = x < 0 ? -((-x + cells_[a] - 1) / cells_[a]) : x / cells_[a];
        const bool outside = wraps != 0 && !periodic_;
        wrap_at_[a].push_back(outside ? kOutside : (x - wraps * cells_[a]) * stride_[a]);
        wrap_shift_[a].push_back(static_cast<double>(wraps) * extent_[a]);
      }
    }
  }

  std::array<std::int64_t, D> cells_{};
  std::array<std::int64_t, D> stride_{};
  std::array<double, D> side_{};
  std::array<double, D> extent_{};
  std::array<int, D> reach_{};
  std::array<std::uint64_t, D> inner_{};  // interior cells per axis: cells - 2 reach, or 0
  std::uint64_t count_ = 0;
  double cell_volume_ = 1.0;
  bool periodic_ = true;
  bool adjacent_only_ = false;
  std::vector<std::array<int, D>> offsets_;
  std::vector<std::int64_t> flat_offsets_;
  // Per axis, coordinate -reach .. n + reach - 1 (offset by reach): its cell's share of the flat
  // index (coordinate times stride), or kOutside beyond a bounded box, and the image shift.
  // kOutside keeps any sum of D shares negative, so a neighbour is inside iff its index is not.
  static constexpr std::int64_t kOutside = std::numeric_limits<std::int64_t>::min() / 4;
  std::array<std::vector<std::int64_t>, D> wrap_at_;
  std::array<std::vector<double>, D> wrap_shift_;
};

}  // namespace pdsgen::detail
