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
      // The cell's parts, merged newest first as one list would hold them (a cell's times are
      // distinct: each part's proposals come later than the one before, and two parts' times
      // are equal with probability 0; a tie would still give the same order every run).
      const std::uint32_t parts = std::uint32_t{1} << (D * part_level_[c]);
      for (std::uint32_t q = first_part_[c]; q < first_part_[c] + parts; ++q) {
        for (std::uint32_t p = head_[q]; p != kNoPoint; p = block(p).next[offset(p)]) {
          assert(n < max_per_cell_);
          cell_points[n++] = p;
        }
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
