// Internal to the core: the engine of the exact linear-time Poisson-disk sampler (Jones & Karger
// 2011, generalised to periodic and bounded boxes in 2D and 3D). This file holds the class: its
// types, its state, run() and the small members the hot paths inline. The larger members are
// defined in the engine_*.h files, by responsibility (listed above the class's state, and in
// SAMPLER.md's table), which this file includes at its end. Public interface and guarantees:
// include/pdsgen/sampler.h. The method and the exactness argument: SAMPLER.md in this folder,
// whose steps the comments name (thinning, local order, order independence, the bounded
// departure, rounding of the output, variable density).
//
// A class template over the dimension and V (a spacing map or not), included by sampler.cpp,
// which instantiates the uniform engine, and by sampler_spacing.cpp, which instantiates the
// variable-density one: in separate units, so that the larger V code does not change how the
// compiler inlines the uniform engine. Everything is in an anonymous namespace, as it was when
// the engine was one unit: each includer gets its own copy of what it uses. The members defined
// out of the class are declared `inline`, as those defined in it are: the compiled code is the
// same as when they were all in the class.
#pragma once

#include <pdsgen/error.h>
#include <pdsgen/rng.h>
#include <pdsgen/sampler.h>

#include "box_mask.h"
#include "cell_grid.h"
#include "cell_parts.h"
#include "chunked_store.h"
#include "cover_geometry.h"
#include "huge_pages.h"
#include "packed_cover.h"
#include "parallel.h"
#include "point_distance.h"
#include "proposal_streams.h"
#include "sampler_model.h"
#include "spacing_field.h"

#include <algorithm>
#include <atomic>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <system_error>
#include <thread>
#include <tuple>
#include <type_traits>
#include <utility>
// SSE2 (every x86-64) takes two comparisons at a time; elsewhere, or with PDSGEN_NO_SIMD (to
// test that path on x86), plain code makes the same decisions.
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
#include <emmintrin.h>
#endif

namespace pdsgen {

namespace {

using detail::cells_per_axis;
using detail::expected_points;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
using detail::kMaxLevel;
constexpr double kFixedUnit = 0x1.0p-32;  // 2^-kMaxLevel
// Sub-cells are dropped when their farthest corner is nearer than R * sqrt(1 - kCoverMargin).
constexpr double kCoverMargin = 1e-12;
// How many levels below the hit sub-cell a wasted dart may split at once (see split()).
// Measured with callgrind and CPU time over 0 to 4: 0 needs the fewest instructions, 1 about
// 6 % more but 20 % fewer visits (the part that misses the cache on large grids); 2 or more
// cost more of both.
constexpr int kEagerLevels = 1;
// A prune that leaves at most this many boxes in a mask splits those whose corners are all
// covered (split_corner_covered()). Fewer leave more darts wasted in them; more split boxes
// that a later ball would have dropped for nothing. Measured with callgrind (instructions per
// point, 3D 1e4, 2D 1e5): 3D 12 without a map; with one (ratios 2, 4, 16) 48 in 3D (13 %, 13 %,
// 10 % fewer than none; 32 or 64 lose at ratio 16 or 2) and 5 in 2D (1-3 %). 2D without a map
// gains nothing (0.1 % at 3 or 4 boxes), so it is off there (0). In 3D with a map, parts at
// least twice as wide as their bound of r (only where the cut stops short, ratio 16 here) take
// 160: at ratio 16 5.6 % fewer than 48 (96: 2.8 %, 256: 1.6 %), 9.9 % at 1e5 points; a wider
// gate from 1.5 times r on costs 7-12 % at ratios 2 and 4. A 3D part whose r varies by less
// than kFlatPart over it takes the gate without a map: at ratio 1.01 15 % fewer than 48, 1.1
// 13 %, 1.3 3.4 %, 1.5 1 %; 2, 4 and 16 within 0.15 % (3D 1e4; 1.02 or 1.1 gain less at 1.1 and
// 2). In 2D no such gate gains more than 1 % (ratio 1.01 to 4).
constexpr std::uint32_t kEagerBoxes = 12;
constexpr double kFlatPart = 1.05;
constexpr std::uint32_t kEagerBoxesMap3 = 48;
constexpr std::uint32_t kEagerBoxesCoarse3 = 160;
constexpr std::uint32_t kEagerBoxesMap2 = 5;
static_assert(kEagerLevels < detail::kScratchLevels,
              "a worker keeps scratch for kEagerLevels + 1 levels");
// kEagerLevels with a map: 0. A part's frame is smaller than a cell, and each extra split costs
// bounds of r. Measured in 2D (1e5): 1 % fewer instructions and CPU time at ratio 4 (2 % and
// 0.5 % fewer instructions at 2 and 16) for 3 % more darts; kEagerBoxesMap2 = 5 stays the best
// of 3, 5 and 8 with it. In 3D: 2.7 % and 1.7 % fewer instructions at ratios 2 and 4 (1e4),
// CPU 0.95-0.97 at ratio 2 (1e5, 3e5), 0.98 at 4; but parts of the deepest cut (8 x 8 x 8, from
// ratio 8) keep kEagerLevels: with 0 for them too, ratio 16 took 1.5 % more CPU (1e5).
constexpr int kEagerLevelsMap = 0;
using detail::kOctantWidth;
// How often sample() calls its progress callback: every so many cells swept or initialised,
// and every so many visits (the first cells' resolution can reach most of a 3D grid, seconds
// of work without a new cell swept). A few thousand of either take about a millisecond.
constexpr std::int64_t kCellsPerProgress = 4096;
constexpr std::uint64_t kVisitsPerProgress = 1024;
// Released 2D cover slots keep buffers up to this many sub-cells.
constexpr std::size_t kKeptCoverCapacity = 16;
// Cover state of a cell; other values index the cell's cover slot.
constexpr std::uint32_t kFresh = 0xffffffffu;    // active, cover = the whole cell
constexpr std::uint32_t kDone = 0xfffffffeu;     // no free space left (or past the time limit)
constexpr std::uint32_t kNoPoint = 0xffffffffu;  // end of a cell's list of points

// Points per block of the point store, and log2 of the cover slots per chunk of the cover store.
// A worker holds one partly used block and up to two chunks of free cover slots.
using detail::kPointBlockBits;
constexpr std::uint32_t kPointsPerBlock = std::uint32_t{1} << kPointBlockBits;
constexpr int kCoverChunkBits = 6;
constexpr std::size_t kCoversPerChunk = std::size_t{1} << kCoverChunkBits;

// Kept points, a block at a time: coordinates, time and the link to the next point of the
// same cell (the cell's list is newest first); with a map, each point's radius.
struct NoRadii {};
struct PointRadii {
  double r[kPointsPerBlock];
};
template <int D, bool V>
struct PointBlock : std::conditional_t<V, PointRadii, NoRadii> {
  double x[kPointsPerBlock * D];
  double time[kPointsPerBlock];
  std::uint32_t next[kPointsPerBlock];
};

// A worker's scratch array, left uninitialized: every slot is written before it is read. With a
// map the arrays are sized for the densest neighbourhood the map allows (tens of megabytes at a
// radius ratio of 16 in 3D); zeroing them, as a std::vector does, touched every page of them in
// every worker, most of which a run never uses.
template <typename T>
class ScratchArray {
 public:
  explicit ScratchArray(std::size_t size) : data_(new T[size]), size_(size) {}
  T* data() { return data_.get(); }
  const T* data() const { return data_.get(); }
  std::size_t size() const { return size_; }
  T& operator[](std::size_t i) { return data_[i]; }
  const T& operator[](std::size_t i) const { return data_[i]; }

 private:
  std::unique_ptr<T[]> data_;
  std::size_t size_;
};

// Thrown inside a worker when another worker has failed or the run was cancelled.
struct Stopped {};

// V: sampling with a spacing map (SAMPLER.md, "Variable density"). Without it (V false) the
// engine is the uniform one, and the code that V adds compiles away.
template <int D, bool V>
class Sampler {
 public:
  explicit Sampler(const SamplerParams& params)
      : params_(params),
        grid_(params),
        side_(sides(grid_)),
        radius2_(detail::cell_radius(params) * detail::cell_radius(params)),
        cover_limit2_(radius2_ * (1.0 - kCoverMargin)),
        mask_(side_, V ? 0.0 : detail::cell_radius(params), cover_limit2_),
        streams_(params.seed),
        threads_(detail::sampler_threads(params)),
        slab_count_(threads_ > 1 ? static_cast<unsigned>(std::min<std::uint64_t>(
                                       grid_.count(), kSlabsPerThread * threads_))
                                 : 1),
        concurrent_(threads_ > 1),
        // With a map, every part of every cell may hold a cover at once.
        covers_(kCoverChunkBits,
                cover_chunks(grid_.count() << (D * detail::max_part_level(params)), threads_)),
        points_(0, point_blocks(params, threads_), point_group(point_blocks(params, threads_))) {
    for (int a = 0; a < D; ++a) extent_[a] = params.extent[a];
    if constexpr (V) {
      field_.emplace(params, detail::spacing_bounds(params).r_max);
      sum_rule_ = params.conflict == ConflictRule::sum;
      init_part_masks(params);
    }
    cell_volume_ = grid_.cell_volume();
    cell_count_ = grid_.count();
    // The points per cell bound the images of a gather.
    max_per_cell_ = static_cast<std::size_t>(detail::max_points_per_cell(params));
    // detail::worker_bytes() models these buffers for the memory estimate.
    const std::size_t images = std::min((grid_.neighbours() + 1) * max_per_cell_,
                                        static_cast<std::size_t>(detail::max_images(params)));
    for (unsigned t = 0; t < threads_; ++t) workers_.emplace_back(images);
    deferred_.resize(slab_count_);
    slab_swept_.reset(new std::atomic<bool>[slab_count_]);
    adopted_.reset(new std::atomic<bool>[slab_count_]);
    leftover_.resize(slab_count_);
  }

  // A limit above every finite time: the run goes on to saturation.
  static constexpr double kNoLimit = std::numeric_limits<double>::max();
  // Count mode (first_limit, next_limit): a further sweep multiplies the limit by at most
  // kCountLimitGrowth; past kSaturateAbove, or when the count is near saturation, it saturates
  // instead.
  static constexpr double kCountLimitGrowth = 64;
  static constexpr double kSaturateAbove = 1e4;

  // The first stop time of the sweep. For a count, theta_N = count * v / V: theta(tau) <= tau,
  // and tau = 1.5 theta_N / (1 - theta_N / theta_J) holds it in one sweep in 2D up to about half
  // saturation (fewer in 3D); more takes a further sweep or two. Near saturation the extra sweeps,
  // each over a grid whose cells all hold covers, cost more than saturating: from 0.9 theta_J on
  // the run saturates (measured at 0.1 to 0.96 theta_J, 2D and 3D).
  //
  // With a map, where the relative density w = (R / r)^d varies: a region's own time is tau / w
  // (its balls are 1 / w as large), so the count is taken against the map's mean w (theta_N is
  // then the fraction of the saturated count, times theta_J) and the time scaled by the mean w
  // of the points, where most of them lie. This is only the first guess of a limit that grows
  // until the count is reached; the points are the same whatever it is.
  double first_limit() {
    if (params_.stop == StopRule::time) return params_.time;
    if (params_.stop != StopRule::count) return kNoLimit;
    double volume = 1;
    for (int a = 0; a < D; ++a) volume *= extent_[a];
    double density = 1, scale = 1;
    if constexpr (V) std::tie(density, scale) = field_->density_means();
    if (!(density > 0)) return kNoLimit;
    const double theta = static_cast<double>(params_.count) * tau_per_time_ / (volume * density);
    const double saturated = D == 2 ? detail::kSaturation2d : detail::kSaturation3d;
    expected_saturated_ = saturated * volume * density / tau_per_time_;
    if (!(theta < 0.9 * saturated)) return kNoLimit;
    return scale * 1.5 * theta / (1 - theta / saturated);
  }

  // The limit of the sweep after one to `limit` that kept `kept` points, short of the count.
  // Near saturation RSA's coverage approaches theta_J as theta_J - theta ~ tau^(-1/d) (Feder
  // 1980, Pomeau 1980, Swendsen 1981), so the count's fraction of the expected saturation is
  // reached near limit * ((1 - have) / (1 - want))^d, have the fraction kept: that times a
  // margin of 1.2, from 1.5 to kCountLimitGrowth times the limit. Further from saturation the
  // law overestimates the time (theta grows faster), which errs towards one sweep; the least
  // growth bounds the sweeps where the expected saturation is too high (with a map it is an
  // estimate); fourfold where it says nothing (a count at or above the expected saturation).
  // Like the first limit this only sets how many sweeps run: the points are the same.
  double next_limit(double limit, std::uint64_t kept) const {
    if (!(limit < kSaturateAbove)) return kNoLimit;
    const double have = static_cast<double>(kept) / expected_saturated_;
    const double want = static_cast<double>(params_.count) / expected_saturated_;
    if (!(want < 1 && have < want)) return 4 * limit;
    const double ratio = (1 - have) / (1 - want);
    double growth = 1.2;
    for (int a = 0; a < D; ++a) growth *= ratio;
    return std::clamp(growth, 1.5, kCountLimitGrowth) * limit;
  }

  PointSet run(SampleStats* stats, const ProgressCallback& progress) {
    // Done cells hold +inf, which must never be within the limit.
    tau_per_time_ = ball_volume(D, params_.radius / 2);
    tau_limit_ = first_limit();
    progress_ = &progress;
    // Allocated without initialising and filled by the workers, with progress on the way: first
    // touching the pages of a large grid takes a noticeable time (0.6 s for 9e6 cells on a
    // small VM).
    time_ = detail::new_large_array<std::atomic<double>>(cell_count_);
    if (concurrent_) claim_ = detail::new_large_array<std::atomic<std::uint8_t>>(cell_count_);
    if constexpr (V) {
      init_parts();
      init_octants();
    } else {
      state_ = detail::new_large_array<std::uint32_t>(cell_count_);
      head_ = detail::new_large_array<std::uint32_t>(cell_count_);
      run_workers([&](Worker& w, unsigned slab) {
        const auto [begin, end] = slab_range(slab);
        for (std::int64_t c = begin; c < end; ++c) {
          if ((c - begin) % kCellsPerProgress == 0) check_progress(w);
          SplitMix64 first = streams_.first(c);
          time_[c].store(first.exponential() / cell_volume_, std::memory_order_relaxed);
          state_[c] = kFresh;
          head_[c] = kNoPoint;
          if (concurrent_) claim_[c].store(0, std::memory_order_relaxed);
        }
      });
    }

    // A count need not wait for saturation: sweep to a time that probably holds `count` points
    // and raise the limit when short. Resolving to a higher limit continues the same run (order
    // independence), so the earliest `count` points are those of the saturated run. Progress
    // stays monotone: each further sweep takes a quarter of what is left of the bar.
    progress_base_ = 0;
    progress_span_ = params_.stop == StopRule::count ? 0.75 : 1.0;
    for (;;) {
      swept_.store(0);
      for (unsigned slab = 0; slab < slab_count_; ++slab) {
        slab_swept_[slab].store(false);
        adopted_[slab].store(false);
        leftover_[slab].clear();
      }
      run_workers([&](Worker& w, unsigned slab) { sweep(w, slab); });
      if (concurrent_) run_workers([&](Worker& w, unsigned slab) { resolve_deferred(w, slab); });
      if (params_.stop != StopRule::count || kept_points() >= params_.count ||
          tau_limit_ == kNoLimit) {
        break;
      }
      tau_limit_ = next_limit(tau_limit_, kept_points());
      progress_base_ += progress_span_;
      progress_span_ *= 0.25;
    }
    if (progress) progress(1.0);
    if (stats) fill_stats(*stats);
    return collect();
  }

 private:
  using Index = typename detail::CellGrid<D>::Index;
  using Mask = detail::BoxMask<D>;
  static constexpr int kMaskLevel = Mask::kLevel;
  static constexpr int kMaskWords = Mask::kWords;
  static constexpr std::size_t kNoTail = ~std::size_t{0};
  // Each child's corners, as bits over the 3^D lattice of all children's corners (the point
  // with digit d_a on axis a is bit sum d_a * 3^a).
  static constexpr std::array<std::uint32_t, (1 << D)> kChildCorners = [] {
    std::array<std::uint32_t, (1 << D)> corners{};
    for (int child = 0; child < (1 << D); ++child) {
      for (int corner = 0; corner < (1 << D); ++corner) {
        int k = 0;
        for (int a = 0, weight = 1; a < D; ++a, weight *= 3) {
          k += (((child >> a) & 1) + ((corner >> a) & 1)) * weight;
        }
        corners[child] |= 1u << k;
      }
    }
    return corners;
  }();
  // Side and volume of a sub-cell of each level, in cell units (exact powers of two).
  static inline const std::array<double, kMaxLevel + 1> kLevelSize = [] {
    std::array<double, kMaxLevel + 1> size{};
    for (int l = 0; l <= kMaxLevel; ++l) size[l] = std::ldexp(1.0, -l);
    return size;
  }();
  static inline const std::array<double, kMaxLevel + 1> kLevelMeasure = [] {
    std::array<double, kMaxLevel + 1> measure{};
    for (int l = 0; l <= kMaxLevel; ++l) measure[l] = std::ldexp(1.0, -D * l);
    return measure;
  }();
  // With a map: a lower bound of r over a sub-cell or a cell, from the map's texels (SAMPLER.md,
  // "Variable density"); kInfinity where no point can be kept.
  struct NoBound {};
  struct Bound {
    double r_lo = 0;
  };
  using BoundBase = std::conditional_t<V, Bound, NoBound>;
  // A dyadic sub-cell in unit-cell coordinates: [lo, lo + 2^-level) on every axis.
  // Corners are fixed-point multiples of 2^-kMaxLevel, so a sub-cell takes 4 * D + 4 bytes
  // (with a map 8 more, its bound of r).
  struct SubCell : BoundBase {
    std::array<std::uint32_t, D> lo;
    std::uint32_t level;
    double corner(int a) const { return lo[a] * kFixedUnit; }
  };
  // The offset of child bit 1 at `level`, in fixed-point units.
  static std::uint32_t child_step(int level) { return std::uint32_t{1} << (kMaxLevel - level); }
  struct Step {
    std::int64_t cell;
    Index index;
  };
  // A slab being swept: its flat cell range and the cells whose walks left it.
  struct Slab {
    std::int64_t begin, end;
    std::pair<std::int64_t, std::int64_t> private_layers;
    std::vector<std::int64_t>* deferred;
    bool holds(std::int64_t c) const { return c >= begin && c < end; }
  };
  // A kept point seen from a cell: its image's coordinates in the cell's frame (and its radius).
  struct ImageRadius {
    double r;
  };
  struct Image : std::conditional_t<V, ImageRadius, NoBound> {
    std::array<double, D> x;
    std::uint32_t point;
  };
  // The cover S_c of an active cell as a visit works on it (Worker::cover): the boxes of its mask
  // and the sub-cells of its tail (with a map, the cell's bound of r, which the mask's boxes are
  // tested with). A 2D slot holds one as it is; a 3D slot packs it between visits (StoredCover).
  struct Cover : BoundBase {
    std::uint64_t mask[kMaskWords] = {};
    std::vector<SubCell> tail;  // dyadic sub-cells finer than the boxes
    double measure = 0;         // |S_c| in cell volumes
    double seen = 0;            // every point kept at or before this time has been applied
    std::uint32_t boxes = 0;    // boxes set in the mask
  };
  // A 3D slot packs its cover between visits (packed_cover.h); 2D covers are a thin front behind
  // the sweep, and their slots hold them as they are.
  using StoredCover = detail::PackedCover<Cover, SubCell, V>;
  using Slot = std::conditional_t<D == 2, Cover, StoredCover>;
  // What one thread needs of its own: scratch buffers, free cover slots, the block its points
  // go to, and its counters. Aligned to a cache line, so that one worker's counters never share
  // a line with another's buffers (that false sharing cost a quarter of the speed-up).
  struct alignas(64) Worker {
    explicit Worker(std::size_t images)
        : images(images),
          fresh_images(images),
          scratch(images * kScratchLevels),
          lattice_masks(scratch.size()) {}
    ScratchArray<Image> images;
    ScratchArray<Image> fresh_images;           // prune(): the points kept since then
    ScratchArray<Image> scratch;                // per level: the balls reaching into a sub-cell
    ScratchArray<std::uint32_t> lattice_masks;  // per level and near ball: lattice points covered
    std::vector<Step> path;
    std::vector<std::uint32_t> free_covers;
    Cover* cover = nullptr;  // the visited cell's cover: 2D its slot, 3D `unpacked`
    Cover unpacked;          // 3D: the visited cell's cover, unpacked from its slot
    // With a map, the part being visited: its corner in box coordinates and in its cell's frame,
    // its sides, volume and mask, its bounds of r, its unit index and its split budget
    // (eager_levels()).
    std::array<double, D> origin{};
    std::array<double, D> part_lo{};
    std::array<double, D> side{};
    double volume = 0;
    const Mask* mask = nullptr;
    double r_lo = 0;
    double r_hi = 0;
    std::uint32_t part = 0;
    int eager_levels = kEagerLevels;
    std::uint32_t last_kept = 0;   // with a map: the point keep() kept last
    std::uint32_t next_point = 0;  // the next id of the worker's block
    std::uint32_t block_end = 0;   // one past the block's last id
    std::uint64_t kept = 0;
    std::uint64_t darts = 0;
    std::uint64_t scans = 0;
    std::uint64_t visits = 0;
    std::uint64_t splits = 0;
    std::uint64_t dropped = 0;
    std::uint64_t clashes = 0;
    std::uint64_t deferred = 0;
    std::uint64_t live_subcells = 0;
    std::uint64_t peak_subcells = 0;
  };

  // Scratch for the split levels, which take them in turn: split() recurses at most kEagerLevels
  // deep, so only that many levels and one more are live at once (detail::worker_bytes()).
  static constexpr std::size_t kScratchLevels = detail::kScratchLevels;
  static std::size_t scratch_slot(int level) {
    return static_cast<std::size_t>(level) % kScratchLevels;
  }

  static std::array<double, D> sides(const detail::CellGrid<D>& grid) {
    std::array<double, D> side;
    for (int a = 0; a < D; ++a) side[a] = grid.side(a);
    return side;
  }

  // Chunks the cover store may need: every cell active at once, and up to two chunks of free
  // slots per worker beside the shared pool (release_cover).
  static std::uint64_t cover_chunks(std::uint64_t cells, unsigned threads) {
    return (cells + kCoversPerChunk - 1) / kCoversPerChunk + 2 * threads + 1;
  }

  // Blocks the point store may need: balls of radius R/2 around the points are disjoint and
  // lie in the box grown by R/2 on every side, which bounds the points; one partly used block
  // per worker on top.
  static std::uint64_t point_blocks(const SamplerParams& params, unsigned threads) {
    // With a map, less a margin for the rounding of r(x) (detail::max_points_per_cell).
    const double spacing = detail::min_spacing(params) * (V ? 1 - 1e-9 : 1.0);
    double grown = 1.0;
    for (int a = 0; a < D; ++a) grown *= params.extent[a] + spacing;
    const double most =
        std::min(grown / ball_volume(D, spacing / 2) + 1, static_cast<double>(kNoPoint - 1));
    return static_cast<std::uint64_t>(most / kPointsPerBlock) + 1 + threads;
  }

  // 2D point blocks allocated together in one huge page (detail::ChunkedStore), where the box
  // can hold many of them: a 2D visit's time goes largely to gathering points from blocks
  // scattered over the store, and with 4 KiB pages most of those reads miss the TLB. A group's
  // worth at most is allocated and unused, at most 1/16 of the store's bound. In 3D a visit's
  // time goes to its cover, and groups measured no gain (10^6 points) for 2 bytes per point.
  static std::size_t point_group(std::uint64_t blocks) {
    const std::size_t group = detail::kHugePageBytes / sizeof(PointBlock<D, V>);
    return D == 2 && blocks >= 16 * group ? group : 1;
  }

  // --- Workers ---------------------------------------------------------------------------

  // The cells of slab s: contiguous runs of the flat (x fastest) order, so slabs of the
  // slowest axis. Several per worker, taken in turn by whichever worker is free, so that a
  // worker whose slabs needed less work does not wait idle at the end.
  static constexpr unsigned kSlabsPerThread = 8;
  // Layers at each end of a slab whose cells other workers' walks may visit (open_to_all): the
  // more, the fewer walks are deferred and the more visits claim.
  static constexpr std::int64_t kSharedLayers = 2;
  // The layers of slab s whose cells are private to its sweep: their neighbourhoods lie in
  // whole layers of the slab, kSharedLayers or more from its ends. None in a slab thinner than
  // kPrivateMargins margins: there the few private cells save less than the walks they defer
  // cost, in time and in covers held.
  static constexpr std::int64_t kPrivateMargins = 6;
  static bool holds(const std::pair<std::int64_t, std::int64_t>& layers, std::int64_t y) {
    return y >= layers.first && y < layers.second;
  }

  // --- The point store ---------------------------------------------------------------------

  const PointBlock<D, V>& block(std::uint32_t point) const {
    return points_[point >> kPointBlockBits];
  }
  PointBlock<D, V>& block(std::uint32_t point) { return points_[point >> kPointBlockBits]; }
  static std::size_t offset(std::uint32_t point) { return point & (kPointsPerBlock - 1); }
  const double* position(std::uint32_t point) const { return block(point).x + offset(point) * D; }

  const Mask& part_mask(int level) const { return level == 0 ? mask_ : part_masks_[level - 1]; }

  // --- Claims: exclusive visits when several workers run -------------------------------------

  void release(std::int64_t m) { claim_[m].store(0, std::memory_order_release); }

  // --- Times, frames and the small tests of the hot paths ----------------------------------------

  double time_of(std::int64_t c) const { return time_[c].load(std::memory_order_relaxed); }
  void set_time(std::int64_t c, double t) { time_[c].store(t, std::memory_order_relaxed); }
  // A unit proposes on its own: a cell, or with a map a part of a cell (the cell's time is its
  // earliest part's). u indexes the units' state_ and head_.
  double unit_time(std::int64_t u) const {
    if constexpr (V) {
      return part_time_[u];
    } else {
      return time_of(u);
    }
  }
  void set_unit_time(std::int64_t u, double t) {
    if constexpr (V) {
      part_time_[u] = t;
    } else {
      set_time(u, t);
    }
  }
  // The frame the darts and covers of the unit being visited live in: the cell's, or with a map
  // the part's (Worker::side and the rest).
  const std::array<double, D>& frame_side(const Worker& w) const {
    if constexpr (V) {
      return w.side;
    } else {
      return side_;
    }
  }
  const Mask& frame_mask(const Worker& w) const {
    if constexpr (V) {
      return *w.mask;
    } else {
      return mask_;
    }
  }
  double frame_volume(const Worker& w) const {
    if constexpr (V) {
      return w.volume;
    } else {
      return cell_volume_;
    }
  }
  double frame_origin(const Worker& w, const Index& im, int a) const {
    if constexpr (V) {
      return w.origin[a];
    } else {
      return static_cast<double>(im[a]) * side_[a];
    }
  }

  static void push_step(std::vector<Step>& path, std::size_t& length, const Step& step) {
    if (length == path.size()) grow(path);
    path[length++] = step;
  }
  [[gnu::noinline]] static void grow(std::vector<Step>& path) { path.resize(2 * path.size() + 16); }

  // Whether a proposal at time t comes before the stop time. Compared as tau = t * v, the very
  // value returned for a kept point, so stopping at a point's returned time keeps that point.
  bool within_limit(double t) const { return t * tau_per_time_ <= tau_limit_; }

  // Whether cell m's next proposal, at time tm, comes before (time, index) of its rival.
  static bool earlier(std::int64_t m, double tm, std::int64_t rival, double rival_time) {
    return tm < rival_time || (tm == rival_time && m < rival);
  }

  // The rule's distance below which points of radii a and b conflict.
  double reach(double a, double b) const {
    return sum_rule_ ? rule_reach<true>(a, b) : rule_reach<false>(a, b);
  }
  template <bool kSum>
  static double rule_reach(double a, double b) {
    return kSum ? 0.5 * (a + b) : larger(a, b);
  }
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
  // The squares of the gaps from a point to a box [lo, hi] along x and y (the lanes), summed:
  // the scalar loop's max(max(lo - x, x - hi), 0) and additions, lane by lane, in its order.
  static double box_gap2_xy(__m128d x, __m128d lo, __m128d hi) {
    __m128d gap = _mm_max_pd(_mm_sub_pd(lo, x), _mm_sub_pd(x, hi));
    gap = _mm_max_pd(gap, _mm_setzero_pd());
    gap = _mm_mul_pd(gap, gap);
    return _mm_cvtsd_f64(gap) + _mm_cvtsd_f64(_mm_unpackhi_pd(gap, gap));
  }
#endif
  // std::max by value, a max instruction with SSE2 (maxsd(b, a) is b > a ? b : a, the same
  // value): GCC took std::max's references as a branch to a load, and made even a plain
  // select squared a branch on the sign; which is larger is a coin toss the predictor loses.
  static double larger(double a, double b) {
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    return _mm_cvtsd_f64(_mm_max_sd(_mm_set_sd(b), _mm_set_sd(a)));
#else
    return a < b ? b : a;
#endif
  }

  // Moves unit u's next proposal on by Exp(rate).
  void advance_time(std::int64_t u, double rate, SplitMix64& rng) {
    assert(rate > 0 && state_[u] != kDone);
    set_unit_time(u, detail::ProposalStreams::next_time(unit_time(u), rate, rng));
  }

  // The most boxes a mask may hold for prune() to call split_corner_covered(); 0: never.
  static constexpr std::uint32_t kEagerGate =
      V ? (D == 3 ? kEagerBoxesMap3 : kEagerBoxesMap2) : (D == 3 ? kEagerBoxes : 0);
  // With a map in 3D a part whose side is at least twice its bound r_lo (the cut stops at
  // level 2, SAMPLER.md "Parts") holds many points, and its boxes need several balls together:
  // there more boxes are worth splitting (kEagerBoxesCoarse3). One over which r varies by less
  // than kFlatPart is split as a cell without a map is (kEagerBoxes).
  std::uint32_t eager_gate(const Worker& w) const {
    if constexpr (V && D == 3) {
      double side = w.side[0];
      for (int a = 1; a < D; ++a) side = std::min(side, w.side[a]);
      if (side >= 2 * w.r_lo) return kEagerBoxesCoarse3;
      if (w.r_hi < kFlatPart * w.r_lo) return kEagerBoxes;
    }
    (void)w;
    return kEagerGate;
  }
  // With a map, how many levels below a wasted dart's sub-cell a part at this level of the cut
  // splits at once: kEagerLevelsMap, but kEagerLevels for 3D parts of the deepest cut.
  static int eager_levels(int level) {
    return D == 3 && level == detail::kMaxPartLevel3d ? kEagerLevels : kEagerLevelsMap;
  }
  // The box of the mask with this index (x fastest) as a sub-cell.
  static SubCell box(std::uint32_t index) {
    SubCell s;
    s.level = kMaskLevel;
    for (int a = 0; a < D; ++a) {
      s.lo[a] = (index % Mask::kSide) * child_step(kMaskLevel);
      index /= Mask::kSide;
    }
    return s;
  }
  static std::uint32_t box_index(const SubCell& s) {
    std::uint32_t index = 0;
    for (int a = D - 1; a >= 0; --a) index = index * Mask::kSide + s.lo[a] / child_step(kMaskLevel);
    return index;
  }

  // --- Cover slots: 2D as they are, 3D packed (StoredCover) -------------------------------

  // Keeps the working cover in its slot when the visit ends (3D: packs it).
  void store_cover(Worker& w, std::uint32_t slot) {
    if constexpr (D == 3) covers_[slot].pack(*w.cover);
  }

  // --- Defined in the engine_*.h files, by responsibility ------------------------------

  // engine_workers.h: the workers: slabs, sweeps, adoption of deferred walks, progress and claims
  // (SAMPLER.md, "Threads").
  std::pair<std::int64_t, std::int64_t> slab_range(unsigned s) const;
  template <typename Task>
  void run_workers(Task&& task);
  void check_progress(Worker& w);
  void sweep(Worker& w, unsigned slab);
  void adopt(Worker& w, unsigned s);
  std::pair<std::int64_t, std::int64_t> private_layers_of(unsigned s) const;
  bool open_to_all(std::int64_t c) const;
  void resolve_deferred(Worker& w, unsigned slab);
  bool claim(std::int64_t m, const Index& im);
  void back_off(Worker& w);

  // engine_points.h: the point store: new points, the statistics and the returned point set
  // (SAMPLER.md, "Rounding of the output").
  std::uint64_t kept_points() const;
  void fill_stats(SampleStats& stats) const;
  PointSet collect();
  std::uint32_t new_point(Worker& w);
  void init_octants();
  std::uint32_t& point_list(const Worker& w, std::int64_t m, std::int64_t u, const double* x,
                            double rx);

  // engine_parts.h: with a map: the cut of cells into parts and the bounds of r over cells, parts
  // and sub-cells (SAMPLER.md, "Variable density").
  void init_part_masks(const SamplerParams& params);
  void init_parts();
  static float float_above(double r);
  void split_bounds(const Worker& w, const SubCell& parent, std::array<SubCell, (1 << D)>& children,
                    std::pair<double, double>& parent_bounds) const;
  std::pair<double, double> cell_bounds(const Index& i) const;
  void parts_bounds(const Index& i, int level, std::pair<double, double>* r) const;

  // engine_order.h: the resolution order: walks to a locally earliest cell (SAMPLER.md,
  // "Resolution", "Local order").
  void resolve(Worker& w, std::int64_t c, const Index& ic, const Slab* own);
  void find_rival(std::int64_t m, const Index& im, double tm, std::int64_t& rival,
                  double& rival_time) const;
  void find_rival_by_index(std::int64_t m, const Index& im, std::int64_t& rival,
                           double& rival_time) const;

  // engine_gather.h: the kept points a visit sees, as images in its frame, and the tests of a dart
  // or a sub-cell against their balls.
  template <bool kFilter>
  std::size_t gather(Worker& w, std::int64_t m, const Index& im, double seen,
                     std::size_t& fresh) const;
  template <bool kFilter, bool kCut>
  std::size_t gather_part(Worker& w, std::int64_t m, const Index& im, double seen,
                          std::size_t& fresh) const;
  template <bool kFilter, bool kCut, bool kSum, bool kOctants, bool kDeep>
  std::size_t gather_part_by(Worker& w, std::int64_t m, const Index& im, double seen,
                             std::size_t& fresh) const;
  bool covers_point(const std::array<double, D>& x, double rx, const Image* images,
                    std::size_t count) const;
  bool covers_subcell(const Worker& w, const SubCell& s, const Image* images,
                      std::size_t count) const;
  template <typename Bounded>
  double cover_limit(const Bounded& b, const Image& image) const;
  void clear_ball(const Worker& w, Cover& cover, const Image& image) const;

  // engine_visit.h: visits: the proposals a locally earliest cell (or part) resolves, and what a
  // kept point does.
  void visit(Worker& w, std::int64_t m, const Index& im, std::int64_t rival, double rival_time);
  void visit_parts(Worker& w, std::int64_t m, const Index& im, std::int64_t rival,
                   double rival_time);
  void run_part(Worker& w, std::int64_t m, const Index& im, int level, std::uint32_t p,
                std::pair<double, std::uint32_t> after, std::int64_t rival, double rival_time);
  bool propose(Worker& w, std::int64_t m, const Index& im, std::int64_t u, std::size_t& count,
               SplitMix64& rng);
  std::array<double, 3> to_box(const Worker& w, const Index& im,
                               const std::array<double, D>& local) const;
  bool keep(Worker& w, std::int64_t m, std::int64_t u, const std::array<double, 3>& x, double rx,
            std::size_t count);
  bool refine_after_keep(Worker& w, std::int64_t m, const Index& im, std::int64_t u,
                         std::size_t& count, SplitMix64& rng);

  // engine_refine.h: the covers: pruning by new balls, thinning, the first cover and the splits of
  // sub-cells hit by wasted darts (SAMPLER.md, "Covers", "Exactness").
  bool prune(Worker& w, std::int64_t u, std::size_t fresh, std::size_t count, SplitMix64& rng);
  void thin(Worker& w, std::int64_t u, double old_measure, double new_measure, SplitMix64& rng);
  std::uint32_t activate(Worker& w, std::int64_t u, std::size_t count);
  bool split_corner_covered(Worker& w, Cover& cover, std::size_t count);
  static double update_measure(Cover& cover);
  void split(Worker& w, const SubCell& parent, const Image* images, std::size_t count, int budget,
             std::vector<SubCell>& cover);
  bool inside_two_balls(const Worker& w, const SubCell& parent, int child,
                        [[maybe_unused]] const SubCell& bound, const Image* near,
                        const std::uint32_t* ball_covers, std::size_t near_count);
  void push_child(Worker& w, const SubCell& parent, int child, std::vector<SubCell>& cover);
  static void reserve_tail(std::vector<SubCell>& tail, std::size_t more);

  // engine_cover_slots.h: the cover slots: where covers live between visits (2D as they are, 3D
  // packed) and their pool (SAMPLER.md, "Memory").
  void finish(Worker& w, std::int64_t u, std::uint32_t slot);
  static void shrink_tail(Worker& w, std::vector<SubCell>& tail, std::size_t kept);
  void load_cover(Worker& w, std::uint32_t slot);
  double stored_seen(std::uint32_t slot) const;
  std::uint32_t acquire_cover(Worker& w);
  void release_cover(Worker& w, std::uint32_t slot);

  // --- State --------------------------------------------------------------------------------

  const SamplerParams& params_;
  const detail::CellGrid<D> grid_;
  const std::array<double, D> side_;  // the grid's, for the hot paths
  const double radius2_;
  const double cover_limit2_;
  const Mask mask_;
  const detail::ProposalStreams streams_;
  const unsigned threads_;     // workers
  const unsigned slab_count_;  // slabs of the grid, shared out among the workers
  const bool concurrent_;      // more than one: visits claim their cells
  const bool periodic_ = params_.boundary == Boundary::periodic;
  // With a map: the field and the conflict rule.
  std::optional<detail::SpacingField<D>> field_;
  bool sum_rule_ = false;
  std::array<double, D> extent_{};
  std::uint64_t cell_count_ = 0;
  std::size_t max_per_cell_ = 1;
  // With a map: the most levels a cell is cut into parts, the cells' smallest side, and the
  // masks of the parts' frames (part_mask).
  int part_level_max_ = 0;
  double side_min_ = 0;
  bool cut_ = false;  // some cell is cut into parts
  // The parts, the cells cut into the most of them (in 3D a word of occupied parts per plane)
  // and the parts that keep their points by octant: for the statistics, and the last two for
  // the gathers (whether any cell needs their paths).
  std::uint64_t part_count_ = 0;
  std::uint64_t finest_cut_cells_ = 0;
  std::uint64_t octant_part_count_ = 0;
  // gather_part(): per axis, 1 / the cells' side, and the margin of a part's box (the rounding
  // of its points' coordinates and of their images; detail::parts_near).
  std::array<double, D> inverse_side_{};
  std::array<double, D> part_margin_{};
  // Per neighbour of for_each_neighbour_offset: its corner in the frame of the cell, and per
  // axis whether it lies below (0), level with (1) or above (2) the cell.
  struct NeighbourBox {
    std::array<double, D> corner{};
    std::array<std::uint8_t, D> side = [] {
      std::array<std::uint8_t, D> level;
      level.fill(1);
      return level;
    }();
  };
  std::vector<NeighbourBox> neighbour_boxes_;
  std::vector<Mask> part_masks_;
  double cell_volume_ = 0;
  double tau_per_time_ = 1;  // tau = t * v
  double tau_limit_ = kInfinity;
  double expected_saturated_ = 0;               // count mode: the points saturation holds, expected
  const ProgressCallback* progress_ = nullptr;  // run()'s
  double progress_base_ = 0;                    // the bar this sweep fills: base + span * swept
  double progress_span_ = 1;

  // Per cell (cell_count_ entries).
  std::unique_ptr<std::atomic<double>[]> time_;         // next proposal time, +inf when done
  std::unique_ptr<std::atomic<std::uint8_t>[]> claim_;  // with several workers: being visited
  // With a map, per cell: its part level, its first part, a bit for each of its parts that
  // holds points, and the largest r of its points.
  std::unique_ptr<std::uint8_t[]> part_level_;
  std::unique_ptr<std::uint32_t[]> first_part_;
  std::unique_ptr<std::uint64_t[]> occupied_;
  // Words of occupied_ per cell: a 3D cell cut at level 3 has 512 parts, a word per plane.
  static constexpr int kPartWords = D == 3 ? 8 : 1;
  std::unique_ptr<float[]> cell_rmax_;
  // With a map, the parts at least kOctantWidth times as wide as their bound of r
  // (init_octants) keep their points in 2^D lists, one per octant (half of the part along every
  // axis; quadrants in 2D), each with the largest r of its points, so that a gather skips the
  // octants out of its reach. Allocated only where some part does: per cell a bit per such part,
  // per part its index among them (or kNoPoint), and per such part k a bit per octant that holds
  // points and its lists (octant o at k 2^D + o).
  std::unique_ptr<std::uint64_t[]> octant_parts_;
  std::unique_ptr<std::uint32_t[]> octant_index_;
  std::unique_ptr<std::uint8_t[]> octant_occupied_;
  std::unique_ptr<std::uint32_t[]> octant_head_;
  std::unique_ptr<float[]> octant_rmax_;
  // Per unit (a cell, with a map a part): cover state, kFresh, kDone or the cover slot, and the
  // newest point or kNoPoint; with a map, per part, its next proposal time and bounds of r.
  std::unique_ptr<std::uint32_t[]> state_;
  std::unique_ptr<std::uint32_t[]> head_;
  std::unique_ptr<double[]> part_time_;
  std::unique_ptr<std::pair<double, double>[]> part_r_;
  detail::ChunkedStore<Slot> covers_;
  detail::ChunkedStore<PointBlock<D, V>> points_;
  std::mutex pool_mutex_;
  std::vector<std::uint32_t> pooled_covers_;
  std::size_t pool_high_ = 0;  // the most slots the pool has held (release_cover)

  std::deque<Worker> workers_;
  std::vector<std::vector<std::int64_t>> deferred_;  // per slab: cells sweep() left to finish
  std::unique_ptr<std::atomic<bool>[]> slab_swept_;  // per slab: its sweep of this pass is done
  std::unique_ptr<std::atomic<bool>[]> adopted_;     // per slab: its deferred cells are taken
  std::vector<std::vector<std::int64_t>> leftover_;  // per slab: what adopt() left to the last pass
  std::atomic<bool> stop_{false};
  std::atomic<std::uint64_t> swept_{0};
};

}  // namespace

// The uniform engine (sampler.cpp) and the variable-density one (sampler_spacing.cpp).
PointSet sample_uniform(const SamplerParams& params, SampleStats* stats,
                        const ProgressCallback& progress);
PointSet sample_variable(const SamplerParams& params, SampleStats* stats,
                         const ProgressCallback& progress);

}  // namespace pdsgen

// The engine's member functions, by responsibility.
#include "engine_cover_slots.h"
#include "engine_gather.h"
#include "engine_order.h"
#include "engine_parts.h"
#include "engine_points.h"
#include "engine_refine.h"
#include "engine_visit.h"
#include "engine_workers.h"
