// Internal to the engine: the point store: new points, the statistics and the returned point set
// (SAMPLER.md, "Rounding of the output"). Member functions of Sampler, included at the end of
// sampler_engine.h, which declares them.
#pragma once

#include "sampler_engine.h"

namespace pdsgen {
namespace {

template <int D, bool V>
inline std::uint64_t Sampler<D, V>::kept_points() const {
  std::uint64_t kept = 0;
  for (const Worker& w : workers_) kept += w.kept;
  return kept;
}

template <int D, bool V>
inline void Sampler<D, V>::fill_stats(SampleStats& stats) const {
  stats = SampleStats{};
  stats.cells = cell_count_;
  stats.threads = threads_;
  for (const Worker& w : workers_) {
    stats.darts += w.darts;
    stats.scans += w.scans;
    stats.visits += w.visits;
    stats.splits += w.splits;
    stats.dropped_slivers += w.dropped;
    stats.clashes += w.clashes;
    stats.deferred += w.deferred;
    stats.peak_subcells += w.peak_subcells;
  }
  stats.parts = part_count_;
  stats.finest_cut_cells = finest_cut_cells_;
  stats.octant_parts = octant_part_count_;
}

// The output in a canonical order that no schedule changes: cells in index order, each
// cell's points in time order. The grid and the covers go first, so that the point store and
// the output are what is held at the end.
template <int D, bool V>
inline PointSet Sampler<D, V>::collect() {
  time_.reset();
  state_.reset();
  claim_.reset();
  part_time_.reset();
  part_r_.reset();
  occupied_.reset();
  cell_rmax_.reset();
  octant_rmax_.reset();
  covers_.clear();
  const std::uint64_t total = kept_points();
  for (Worker& w : workers_) w = Worker(0);
  PointSet out;
  out.dimension = D;
  for (int a = 0; a < D; ++a) out.extent[a] = extent_[a];
  out.radius = params_.radius;
  out.boundary = params_.boundary;
  // Reserved first, so that the pages the zero-fill touches can be huge ones.
  const auto allocate = [](std::vector<double>& v, std::size_t n) {
    v.reserve(n);
    detail::advise_huge_pages(v.data(), n * sizeof(double));
    v.resize(n);
  };
  allocate(out.positions, static_cast<std::size_t>(total) * D);
  allocate(out.times, static_cast<std::size_t>(total));
  if constexpr (V) allocate(out.radii, static_cast<std::size_t>(total));
  double* position = out.positions.data();
  double* time = out.times.data();
  double* radius = out.radii.data();
  std::vector<std::uint32_t> cell_points(max_per_cell_);
  for (std::uint64_t c = 0; c < cell_count_; ++c) {
    std::size_t n = 0;
    if constexpr (V) {
      // The lists of the cell's parts (or of their octants), merged newest first as one list
      // would hold them (a cell's times are distinct: each part's proposals come later than
      // the one before, and two parts' times are equal with probability 0; a tie would still
      // give the same order every run). A cell whose parts keep octants is cut (parts > 1).
      const std::uint32_t parts = std::uint32_t{1} << (D * part_level_[c]);
      const auto add = [&](std::uint32_t head) {
        for (std::uint32_t p = head; p != kNoPoint; p = block(p).next[offset(p)]) {
          assert(n < max_per_cell_);
          cell_points[n++] = p;
        }
      };
      const std::uint64_t by_octant = octant_part_count_ != 0 ? octant_parts_[c] : 0;
      for (std::uint32_t q = 0; q < parts; ++q) {
        // (A cell of more than 64 parts has none by octant.)
        if (q >= 64 || ((by_octant >> q) & 1) == 0) {
          add(head_[first_part_[c] + q]);
          continue;
        }
        const std::size_t k = octant_index_[first_part_[c] + q];
        for (std::uint32_t o = 0; o < (1u << D); ++o) add(octant_head_[(k << D) + o]);
      }
      if (parts > 1) {
        std::sort(cell_points.begin(), cell_points.begin() + static_cast<std::ptrdiff_t>(n),
                  [&](std::uint32_t p, std::uint32_t q) {
                    return block(p).time[offset(p)] > block(q).time[offset(q)];
                  });
        assert(std::adjacent_find(cell_points.begin(),
                                  cell_points.begin() + static_cast<std::ptrdiff_t>(n),
                                  [&](std::uint32_t p, std::uint32_t q) {
                                    return block(p).time[offset(p)] < block(q).time[offset(q)];
                                  }) == cell_points.begin() + static_cast<std::ptrdiff_t>(n));
      }
    } else {
      for (std::uint32_t p = head_[c]; p != kNoPoint; p = block(p).next[offset(p)]) {
        assert(n < max_per_cell_);
        cell_points[n++] = p;
      }
    }
    while (n > 0) {
      const std::uint32_t p = cell_points[--n];
      const PointBlock<D, V>& b = block(p);
      for (int a = 0; a < D; ++a) *position++ = b.x[offset(p) * D + a];
      *time++ = b.time[offset(p)] * tau_per_time_;
      if constexpr (V) *radius++ = b.r[offset(p)];
    }
  }
  assert(time == out.times.data() + out.times.size());
  return out;
}

// With a map: which parts keep their points by octant (octant_parts_). A point of a
// neighbouring part's octant that does not touch the visited part lies at least half a part's
// side from it, and a gather reaches about r from its part: the octants pay only where a part
// is several times as wide as r and holds many points, where the cut stops short (its deepest
// level).
template <int D, bool V>
inline void Sampler<D, V>::init_octants() {
  if (!cut_) return;
  const auto by_octant = [&](std::uint64_t c, std::uint32_t q) {
    const int level = part_level_[c];
    // Only parts at the cap of the cut, or a level less in 3D (detail::part_level), can be this
    // wide; not those of a 3D cell cut at the cap, whose parts are more than the bits of a word.
    return level > 0 && !(D == 3 && level == detail::kMaxPartLevel3d) &&
           side_min_ * kLevelSize[level] >= kOctantWidth * part_r_[first_part_[c] + q].first;
  };
  // Counted first: a run without such parts keeps none of the arrays.
  std::uint64_t count = 0;
  for (std::uint64_t c = 0; c < cell_count_; ++c) {
    for (std::uint32_t q = 0; q < (std::uint32_t{1} << (D * part_level_[c])); ++q) {
      count += by_octant(c, q);
    }
  }
  octant_part_count_ = count;
  if (count == 0) return;
  if ((count << D) >= kNoPoint) {
    throw Error(ErrorCode::resource_limit, "extent", "more than 2^32 - 2 octants of parts");
  }
  const std::uint64_t parts =
      first_part_[cell_count_ - 1] + (std::uint64_t{1} << (D * part_level_[cell_count_ - 1]));
  octant_parts_ = detail::new_large_array<std::uint64_t>(cell_count_);
  octant_index_ = detail::new_large_array<std::uint32_t>(parts);
  std::uint32_t k = 0;
  for (std::uint64_t c = 0; c < cell_count_; ++c) {
    octant_parts_[c] = 0;
    for (std::uint32_t q = 0; q < (std::uint32_t{1} << (D * part_level_[c])); ++q) {
      const bool octants = by_octant(c, q);
      octant_index_[first_part_[c] + q] = octants ? k++ : kNoPoint;
      assert(!octants || q < 64);
      if (octants) octant_parts_[c] |= std::uint64_t{1} << q;
    }
  }
  octant_occupied_ = detail::new_large_array<std::uint8_t>(count);
  octant_head_ = detail::new_large_array<std::uint32_t>(count << D);
  octant_rmax_ = detail::new_large_array<float>(count << D);
  std::fill(octant_occupied_.get(), octant_occupied_.get() + count, std::uint8_t{0});
  std::fill(octant_head_.get(), octant_head_.get() + (count << D), kNoPoint);
  std::fill(octant_rmax_.get(), octant_rmax_.get() + (count << D), 0.0f);
}

// The list that a point unit u (of cell m) keeps at box coordinates x, of radius rx, joins: the
// unit's own, or when the part keeps its points by octant that of its octant (the half of the
// part's box on each axis that x lies in; a point on the mid-plane goes above it), which this
// marks as occupied and whose bound of r it raises to rx. The gather relies on it: a point lies
// in its octant's box up to the rounding of its coordinates (part_margin_).
template <int D, bool V>
inline std::uint32_t& Sampler<D, V>::point_list(const Worker& w, std::int64_t m, std::int64_t u,
                                                const double* x, double rx) {
  if constexpr (V) {
    if (octant_part_count_ != 0 && octant_index_[u] != kNoPoint) {
      std::uint32_t octant = 0;
      for (int a = 0; a < D; ++a) {
        octant |= static_cast<std::uint32_t>(x[a] >= w.origin[a] + 0.5 * w.side[a]) << a;
      }
      const std::size_t k = octant_index_[u];
      const std::size_t list = (k << D) + octant;
      octant_occupied_[k] = static_cast<std::uint8_t>(octant_occupied_[k] | (1u << octant));
      octant_rmax_[list] = std::max(octant_rmax_[list], float_above(rx));
      return octant_head_[list];
    }
  }
  (void)w, (void)m, (void)x, (void)rx;
  return head_[u];
}

// A new point's id in worker w's block (a fresh block when it is full).
template <int D, bool V>
inline std::uint32_t Sampler<D, V>::new_point(Worker& w) {
  if (w.next_point == w.block_end) {
    const std::uint32_t b = points_.add_chunk();
    if (b == points_.kFull) {
      throw Error(ErrorCode::resource_limit, "extent", "more than 2^32 - 2 points");
    }
    w.next_point = b << kPointBlockBits;
    w.block_end = w.next_point + kPointsPerBlock;
  }
  ++w.kept;
  return w.next_point++;
}

}  // namespace
}  // namespace pdsgen
