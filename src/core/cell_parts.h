// Internal to the core: the parts of a grid cell. With a spacing map the variable-density engine
// cuts a cell where r is small into 2^level equal boxes per axis (detail::part_level), each a
// process of its own; parts are numbered x fastest, and a cell's parts are the bits of a 64-bit
// word (a 3D cell of 8 x 8 x 8 parts: a word per plane of them, part_ranges). This is the geometry
// a visit needs: a part's index per axis, and which parts of a neighbouring cell can hold a point
// near a given box.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>

namespace pdsgen::detail {

// Part q's index along axis a, in a cell cut into 2^level parts per axis.
inline std::uint32_t part_index(std::uint32_t q, int level, int a) {
  return (q >> (level * a)) & ((std::uint32_t{1} << level) - 1);
}

// The margin of parts_near along an axis of cells of this side in a box of this extent: the
// rounding of the points' coordinates (a point lies in the box of the part that kept it up to a
// few ulp of the extent), of their images in a neighbour's frame and of parts_near's products.
inline double part_margin(double side, double extent) {
  return 1e-9 * side + 1e-12 * extent;
}

// Words with bit k * 2^s set for k = first .. last (entry spread_index(s, first, last)), s from 1
// to 4: the rows (2^s = parts per axis) or planes (its square) of a range of parts.
constexpr int spread_index(int s, int first, int last) {
  return (s * 8 + first) * 8 + last;
}
inline constexpr std::array<std::uint64_t, 5 * 8 * 8> kSpread = [] {
  std::array<std::uint64_t, 5 * 8 * 8> spread{};
  for (int s = 1; s <= 4; ++s) {
    for (int first = 0; first < 8; ++first) {
      for (int last = first; last < 8 && (last << s) < 64; ++last) {
        std::uint64_t word = 0;
        for (int k = first; k <= last; ++k) word |= std::uint64_t{1} << (k << s);
        spread[spread_index(s, first, last)] = word;
      }
    }
  }
  return spread;
}();

// The ranges of part indices [first[a], last[a]] per axis whose boxes come within `reach` of the
// box [lo, lo + extent) along that axis, for parts_near below; false where none does along some
// axis. A 3D cell of 8 x 8 x 8 parts takes these directly, as its parts are more than the bits
// of a word: the x-y word of a range of planes.
template <int D>
__attribute__((always_inline)) inline bool part_ranges(
    int level, const std::array<double, D>& inverse_side, const double* lo, const double* extent,
    double reach, const std::array<double, D>& margin, int* first, int* last) {
  const int per_axis = 1 << level;
  for (int a = 0; a < D; ++a) {
    // In units of the parts' side.
    const double scale = inverse_side[a] * per_axis;
    const double from = (lo[a] - reach - margin[a]) * scale;
    const double to = (lo[a] + extent[a] + reach + margin[a]) * scale;
    if (!(to >= 0 && from < per_axis)) return false;
    // Truncation: a negative `from` gives 0 either way, and `to` is not negative.
    first[a] = std::max(0, static_cast<int>(from));
    last[a] = std::min(per_axis - 1, static_cast<int>(to));
  }
  return true;
}

// The parts (bits) of a cell of sides 1 / inverse_side cut at `level` (1 or more) whose boxes
// come within `reach` of the box [lo, lo + extent) along every axis, lo in the cell's frame (its
// corner at 0); 0 when the box is out of reach of the whole cell. A part's box coming within
// reach along every axis is necessary for a point of the part to lie within reach of the box,
// so the caller tests the points of those parts alone. `margin`: part_margin per axis.
template <int D>
__attribute__((always_inline)) inline std::uint64_t parts_near(
    int level, const std::array<double, D>& inverse_side, const double* lo, const double* extent,
    double reach, const std::array<double, D>& margin) {
  const int per_axis = 1 << level;
  int first[D], last[D];
  // part_ranges(), written out: calling it measured more instructions (callgrind, sampling
  // call): 0.07 % at 2D 1e5 and 0.1 % at 3D 3e4, ratio 4; 1.3 % at 3D 1e4, ratio 16.
  for (int a = 0; a < D; ++a) {
    const double scale = inverse_side[a] * per_axis;
    const double from = (lo[a] - reach - margin[a]) * scale;
    const double to = (lo[a] + extent[a] + reach + margin[a]) * scale;
    if (!(to >= 0 && from < per_axis)) return 0;
    first[a] = std::max(0, static_cast<int>(from));
    last[a] = std::min(per_axis - 1, static_cast<int>(to));
  }
  // A row of parts along x, copied to every row and plane of the range: the product with a
  // word of one bit per copy (the copies' bits are disjoint, so nothing carries).
  const std::uint64_t row = ((std::uint64_t{2} << (last[0] - first[0])) - 1) << first[0];
  std::uint64_t parts = row * kSpread[spread_index(level, first[1], last[1])];
  if constexpr (D == 3) parts *= kSpread[spread_index(2 * level, first[2], last[2])];
  return parts;
}

// Per axis, for the cells below (0), level with (1) and above (2) a part's cell: the square of
// the gap between the part's box [lo, lo + extent) (its cell's frame) and that cell, less the
// margin (part_margin). A cell whose squares sum to at least (1 + 1e-9) reach^2 holds no point
// that the gather's test keeps for a reach up to `reach`: a point lies in its cell's box up to
// the margin. A cell further away than the next one is no nearer (neighbour_side).
template <int D>
void neighbour_gaps2(const double* lo, const double* extent, const std::array<double, D>& side,
                     const std::array<double, D>& margin, double (&gap2)[D][3]) {
  for (int a = 0; a < D; ++a) {
    const double below = std::max(lo[a] - margin[a], 0.0);
    const double above = std::max(side[a] - (lo[a] + extent[a]) - margin[a], 0.0);
    gap2[a][0] = below * below;
    gap2[a][1] = 0;
    gap2[a][2] = above * above;
  }
}
// The index into neighbour_gaps2 of a cell offset along an axis.
inline int neighbour_side(int offset) {
  return std::min(std::max(offset, -1), 1) + 1;
}

}  // namespace pdsgen::detail
