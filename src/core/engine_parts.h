// Internal to the engine: with a map: the cut of cells into parts and the bounds of r over cells,
// parts and sub-cells (SAMPLER.md, "Variable density"). Member functions of Sampler, included at
// the end of sampler_engine.h, which declares them.
#pragma once

#include "sampler_engine.h"

namespace pdsgen {
namespace {

// With a map: the masks of the parts' frames (level 0 is the cell's, mask_), and the part
// levels' bound.
template <int D, bool V>
inline void Sampler<D, V>::init_part_masks(const SamplerParams& params) {
  part_level_max_ = detail::max_part_level(params);
  side_min_ = *std::min_element(side_.begin(), side_.end());
  for (int a = 0; a < D; ++a) {
    inverse_side_[a] = 1 / side_[a];
    part_margin_[a] = detail::part_margin(side_[a], extent_[a]);
  }
  for (std::size_t n = 0; n < grid_.neighbours(); ++n) {
    NeighbourBox box;
    for (int a = 0; a < D; ++a) {
      const int off = grid_.neighbour_offset(n)[a];
      box.corner[a] = off * side_[a];
      box.side[a] = static_cast<std::uint8_t>(detail::neighbour_side(off));
    }
    neighbour_boxes_.push_back(box);
  }
  for (int level = 1; level <= part_level_max_; ++level) {
    std::array<double, D> side;
    for (int a = 0; a < D; ++a) side[a] = side_[a] * kLevelSize[level];
    part_masks_.emplace_back(side, 0.0, cover_limit2_);
  }
}

// With a map: cuts every cell into its parts (detail::part_level) and gives each part its
// bounds of r and its first proposal time; a cell's time is its earliest part's.
template <int D, bool V>
inline void Sampler<D, V>::init_parts() {
  // Each cell's bounds of r, while the parts are made.
  std::unique_ptr<std::pair<double, double>[]> cell_r(new std::pair<double, double>[cell_count_]);
  part_level_ = detail::new_large_array<std::uint8_t>(cell_count_);
  run_workers([&](Worker& w, unsigned slab) {
    const auto [begin, end] = slab_range(slab);
    for (std::int64_t c = begin; c < end; ++c) {
      if ((c - begin) % kCellsPerProgress == 0) check_progress(w);
      cell_r[c] = cell_bounds(grid_.unflatten(c));
      const double r_lo = cell_r[c].first;
      part_level_[c] = static_cast<std::uint8_t>(
          r_lo == kInfinity ? 0
                            : std::min(detail::part_level(D, side_min_, r_lo), part_level_max_));
    }
  });
  first_part_ = detail::new_large_array<std::uint32_t>(cell_count_);
  std::uint64_t parts = 0, finest = 0;
  for (std::uint64_t c = 0; c < cell_count_; ++c) {
    first_part_[c] = static_cast<std::uint32_t>(parts);
    parts += std::uint64_t{1} << (D * part_level_[c]);
    cut_ = cut_ || part_level_[c] > 0;
    finest += part_level_[c] == (D == 2 ? detail::kMaxPartLevel2d : detail::kMaxPartLevel3d);
    if (parts >= kNoPoint) {
      throw Error(ErrorCode::resource_limit, "extent", "more than 2^32 - 2 parts of cells");
    }
  }
  part_count_ = parts;
  finest_cut_cells_ = finest;
  part_time_ = detail::new_large_array<double>(parts);
  state_ = detail::new_large_array<std::uint32_t>(parts);
  head_ = detail::new_large_array<std::uint32_t>(parts);
  part_r_ = detail::new_large_array<std::pair<double, double>>(parts);
  occupied_ = detail::new_large_array<std::uint64_t>(cell_count_ * kPartWords);
  cell_rmax_ = detail::new_large_array<float>(cell_count_);
  run_workers([&](Worker& w, unsigned slab) {
    const auto [begin, end] = slab_range(slab);
    for (std::int64_t c = begin; c < end; ++c) {
      if ((c - begin) % kCellsPerProgress == 0) check_progress(w);
      if (concurrent_) claim_[c].store(0, std::memory_order_relaxed);
      for (int k = 0; k < kPartWords; ++k) occupied_[c * kPartWords + k] = 0;
      cell_rmax_[c] = 0;
      const int level = part_level_[c];
      const Index ic = grid_.unflatten(c);
      const double volume = cell_volume_ * kLevelMeasure[level];
      double earliest = kInfinity;
      if (level == 0) {
        part_r_[first_part_[c]] = cell_r[c];
      } else {
        parts_bounds(ic, level, &part_r_[first_part_[c]]);
      }
      for (std::uint32_t q = 0; q < (std::uint32_t{1} << (D * level)); ++q) {
        const std::uint32_t u = first_part_[c] + q;
        head_[u] = kNoPoint;
        // A part where the density is 0 everywhere has no free space: it never proposes.
        if (part_r_[u].first == kInfinity) {
          part_time_[u] = kInfinity;
          state_[u] = kDone;
          continue;
        }
        SplitMix64 first = detail::ProposalStreams::first_of(streams_.part_key(c, q, level));
        part_time_[u] = first.exponential() / volume;
        state_[u] = kFresh;
        earliest = std::min(earliest, part_time_[u]);
      }
      time_[c].store(earliest, std::memory_order_relaxed);
    }
  });
}

// The least float at or above r: a cell's bound of the r of its points in half the bytes.
template <int D, bool V>
inline float Sampler<D, V>::float_above(double r) {
  float f = static_cast<float>(r);
  if (static_cast<double>(f) < r) f = std::nextafter(f, std::numeric_limits<float>::infinity());
  return f;
}

// With a map: the bounds of r over the parent and the lower bound of each child (r_lo), from
// one evaluation of the map per point of the boxes' shared candidate grid
// (SpacingField::split_bounds). The children's faces are the parent's corner plus 0, half or
// size in exact dyadic cell units, so each box's faces are the same doubles that bounds() of
// that box alone would take.
template <int D, bool V>
inline void Sampler<D, V>::split_bounds(const Worker& w, const SubCell& parent,
                                        std::array<SubCell, (1 << D)>& children,
                                        std::pair<double, double>& parent_bounds) const {
  double lo[D], mid[D], hi[D];
  const double size = kLevelSize[parent.level];
  for (int a = 0; a < D; ++a) {
    lo[a] = w.origin[a] + parent.corner(a) * w.side[a];
    mid[a] = w.origin[a] + (parent.corner(a) + 0.5 * size) * w.side[a];
    hi[a] = w.origin[a] + (parent.corner(a) + size) * w.side[a];
  }
  double child_lower[1 << D];
  parent_bounds = field_->split_bounds(lo, mid, hi, child_lower);
  for (int child = 0; child < (1 << D); ++child) children[child].r_lo = child_lower[child];
}

// With a map: bounds of r over cell i, and over each of its parts at `level` (into r[q]; the
// boxes that run_part() gives the parts: corners and sides computed the same way).
template <int D, bool V>
inline std::pair<double, double> Sampler<D, V>::cell_bounds(const Index& i) const {
  double lo[D], hi[D];
  for (int a = 0; a < D; ++a) {
    lo[a] = static_cast<double>(i[a]) * side_[a];
    hi[a] = lo[a] + side_[a];
  }
  return field_->bounds(lo, hi);
}

template <int D, bool V>
inline void Sampler<D, V>::parts_bounds(const Index& i, int level,
                                        std::pair<double, double>* r) const {
  constexpr int kMost = detail::SpacingField<D>::kMostGridBoxes;
  static_assert((1 << detail::kMaxPartLevel2d) <= kMost && (1 << detail::kMaxPartLevel3d) <= kMost,
                "a cell's parts along an axis fit grid_bounds()");
  // Part q's box along axis a is the one of index part_index(q, level, a), x fastest.
  double lo[D][kMost], hi[D][kMost];
  for (int a = 0; a < D; ++a) {
    const double side = side_[a] * kLevelSize[level];
    for (int k = 0; k < (1 << level); ++k) {
      lo[a][k] = static_cast<double>(i[a]) * side_[a] + static_cast<double>(k) * side;
      hi[a][k] = lo[a][k] + 1.0 * side;
    }
  }
  if constexpr (D == 2) {
    field_->grid_bounds(lo, hi, 1 << level, r);
  } else {
    // In 3D each part's own bounds() measured cheaper: its parts span more texels, whose
    // centres multiply the shared grid's points.
    for (std::uint32_t q = 0; q < (std::uint32_t{1} << (D * level)); ++q) {
      double box_lo[D], box_hi[D];
      for (int a = 0; a < D; ++a) {
        box_lo[a] = lo[a][detail::part_index(q, level, a)];
        box_hi[a] = hi[a][detail::part_index(q, level, a)];
      }
      r[q] = field_->bounds(box_lo, box_hi);
    }
  }
}

}  // namespace
}  // namespace pdsgen
