// Internal to the core: the engine of the exact linear-time Poisson-disk sampler (Jones & Karger
// 2011, generalised to periodic and bounded boxes in 2D and 3D): the resolution order, visits,
// darts and the covers of the cells' free regions. Public interface and guarantees:
// include/pdsgen/sampler.h. The method and the exactness argument: SAMPLER.md in this folder,
// whose steps the comments below name (thinning, local order, order independence, the bounded
// departure, rounding of the output, variable density).
//
// A class template over the dimension and V (a spacing map or not), included by sampler.cpp,
// which instantiates the uniform engine, and by sampler_spacing.cpp, which instantiates the
// variable-density one: in separate units, so that the larger V code does not change how the
// compiler inlines the uniform engine. Everything is in an anonymous namespace, as it was when
// the engine was one unit: each includer gets its own copy of what it uses.
#pragma once

#include <pdsgen/error.h>
#include <pdsgen/rng.h>
#include <pdsgen/sampler.h>

#include "box_mask.h"
#include "cell_grid.h"
#include "cell_parts.h"
#include "chunked_store.h"
#include "cover_geometry.h"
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
// gate from 1.5 times r on costs 7-12 % at ratios 2 and 4.
constexpr std::uint32_t kEagerBoxes = 12;
constexpr std::uint32_t kEagerBoxesMap3 = 48;
constexpr std::uint32_t kEagerBoxesCoarse3 = 160;
constexpr std::uint32_t kEagerBoxesMap2 = 5;
static_assert(kEagerLevels < detail::kScratchLevels,
              "a worker keeps scratch for kEagerLevels + 1 levels");
// kEagerLevels with a map in 2D: 0. A part's frame is smaller than a cell, and each extra split
// costs bounds of r; measured (2D 1e5) 1 % fewer instructions and CPU time at ratio 4 (2 % and
// 0.5 % fewer instructions at 2 and 16) for 3 % more darts; kEagerBoxesMap2 = 5 stays the best
// of 3, 5 and 8 with it.
constexpr int kEagerLevelsMap2 = 0;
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
        points_(0, point_blocks(params, threads_)) {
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
    const std::size_t images = (grid_.neighbours() + 1) * max_per_cell_;
    for (unsigned t = 0; t < threads_; ++t) workers_.emplace_back(images);
    deferred_.resize(slab_count_);
    slab_swept_.reset(new std::atomic<bool>[slab_count_]);
    adopted_.reset(new std::atomic<bool>[slab_count_]);
    leftover_.resize(slab_count_);
  }

  // A limit above every finite time: the run goes on to saturation.
  static constexpr double kNoLimit = std::numeric_limits<double>::max();
  // Count mode (first_limit): each further sweep multiplies the limit by this; past
  // kSaturateAbove, or when the count is near saturation, it saturates instead.
  static constexpr double kCountLimitGrowth = 4;
  static constexpr double kSaturateAbove = 1e4;

  // The first stop time of the sweep. For a count, theta_N = count * v / V: theta(tau) <= tau,
  // and tau = 1.5 theta_N / (1 - theta_N / theta_J) holds it in one sweep in 2D up to about half
  // saturation (fewer in 3D); more takes a further sweep or two. Near saturation the extra sweeps,
  // each over a grid whose cells all hold covers, cost more than saturating: from 0.9 theta_J on
  // the run saturates (measured at 0.1 to 0.96 theta_J, 2D and 3D).
  double first_limit() const {
    if (params_.stop == StopRule::time) return params_.time;
    // With a map the count's time is not known from the coverage: a count saturates.
    if (params_.stop != StopRule::count || V) return kNoLimit;
    double volume = 1;
    for (int a = 0; a < D; ++a) volume *= extent_[a];
    const double theta = static_cast<double>(params_.count) * tau_per_time_ / volume;
    const double saturated = D == 2 ? detail::kSaturation2d : detail::kSaturation3d;
    if (!(theta < 0.9 * saturated)) return kNoLimit;
    return 1.5 * theta / (1 - theta / saturated);
  }

  PointSet run(SampleStats* stats, const ProgressCallback& progress) {
    // Done cells hold +inf, which must never be within the limit.
    tau_per_time_ = ball_volume(D, params_.radius / 2);
    tau_limit_ = first_limit();
    progress_ = &progress;
    // Allocated without initialising and filled by the workers, with progress on the way: first
    // touching the pages of a large grid takes a noticeable time (0.6 s for 9e6 cells on a
    // small VM).
    time_.reset(new std::atomic<double>[cell_count_]);
    if (concurrent_) claim_.reset(new std::atomic<std::uint8_t>[cell_count_]);
    if constexpr (V) {
      init_parts();
    } else {
      state_.reset(new std::uint32_t[cell_count_]);
      head_.reset(new std::uint32_t[cell_count_]);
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
      tau_limit_ = tau_limit_ < kSaturateAbove ? kCountLimitGrowth * tau_limit_ : kNoLimit;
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
    // its sides, volume and mask, its bounds of r and its unit index.
    std::array<double, D> origin{};
    std::array<double, D> part_lo{};
    std::array<double, D> side{};
    double volume = 0;
    const Mask* mask = nullptr;
    double r_lo = 0;
    double r_hi = 0;
    std::uint32_t part = 0;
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

  // --- Workers ---------------------------------------------------------------------------

  // The cells of slab s: contiguous runs of the flat (x fastest) order, so slabs of the
  // slowest axis. Several per worker, taken in turn by whichever worker is free, so that a
  // worker whose slabs needed less work does not wait idle at the end.
  static constexpr unsigned kSlabsPerThread = 8;
  // Layers at each end of a slab whose cells other workers' walks may visit (open_to_all): the
  // more, the fewer walks are deferred and the more visits claim.
  static constexpr std::int64_t kSharedLayers = 2;
  std::pair<std::int64_t, std::int64_t> slab_range(unsigned s) const {
    const auto cells = static_cast<std::int64_t>(cell_count_);
    return {cells * s / slab_count_, cells * (s + 1) / slab_count_};
  }

  // Runs task(worker, slab) for every slab on the workers (the calling thread is worker 0,
  // detail::run_parts) and waits for all. A thread that cannot be started leaves its share to
  // the others: the output does not depend on who does the work. A failure stops every worker
  // (they throw Stopped at their next check) and is rethrown.
  template <typename Task>
  void run_workers(Task&& task) {
    stop_.store(false);
    detail::run_parts(
        threads_, slab_count_, stop_,
        [&](std::size_t slab, std::size_t worker) {
          try {
            task(workers_[worker], static_cast<unsigned>(slab));
          } catch (const Stopped&) {
          }
        },
        [&] {
          try {
            check_progress(workers_[0]);
          } catch (const Stopped&) {
          }
        });
  }

  // Worker 0 reports the fraction swept to the progress callback (and throws when it cancels);
  // every worker stops when another has failed.
  void check_progress(Worker& w) {
    if (stop_.load(std::memory_order_relaxed)) throw Stopped{};
    if (&w != &workers_[0] || !*progress_) return;
    const double swept = static_cast<double>(swept_.load(std::memory_order_relaxed));
    const double fraction =
        progress_base_ + progress_span_ * swept / static_cast<double>(cell_count_);
    if (!(*progress_)(fraction)) throw Error(ErrorCode::cancelled, "", "sampling was cancelled");
  }

  // Resolves every proposal of slab s's cells up to tau_limit_. With several workers a cell whose
  // walk would leave the slab for cells open_to_all() refuses goes to the slab's deferred list
  // instead (SAMPLER.md, "Threads").
  void sweep(Worker& w, unsigned slab) {
    const auto [begin, end] = slab_range(slab);
    const Slab own{begin, end, private_layers_of(slab), &deferred_[slab]};
    own.deferred->clear();
    Index index = grid_.unflatten(begin);
    for (std::int64_t c = begin; c < end; ++c) {
      if ((c - begin) % kCellsPerProgress == 0) {
        if (c > begin) swept_.fetch_add(kCellsPerProgress, std::memory_order_relaxed);
        check_progress(w);
      }
      resolve(w, c, index, concurrent_ ? &own : nullptr);
      grid_.advance(index);
    }
    if (!concurrent_) return;
    // The slabs next to this one may be swept by now, which lets some deferred walks through.
    std::vector<std::int64_t> retry;
    retry.swap(*own.deferred);
    for (const std::int64_t c : retry) resolve(w, c, grid_.unflatten(c), &own);
    w.deferred += own.deferred->size();
    slab_swept_[slab].store(true);
    // Deferred cells hold their covers until resolved: finish them as soon as every slab next
    // to theirs is swept, not at the end of the pass.
    for (const unsigned next : {slab + slab_count_ - 1, slab, slab + 1})
      adopt(w, next % slab_count_);
  }

  // Resolves the cells deferred in slab s once s and the slabs on either side are swept, by
  // walks that may visit any cell open_to_all() allows, each visit claimed; a walk that would
  // go elsewhere leaves its cell to the last pass.
  void adopt(Worker& w, unsigned s) {
    for (const unsigned n : {s + slab_count_ - 1, s, s + 1}) {
      if (!slab_swept_[n % slab_count_].load()) return;
    }
    if (adopted_[s].exchange(true)) return;
    const Slab guest{0, 0, {0, 0}, &leftover_[s]};
    for (const std::int64_t c : deferred_[s]) resolve(w, c, grid_.unflatten(c), &guest);
  }

  // The layers of slab s whose cells are private to its sweep: their neighbourhoods lie in
  // whole layers of the slab, kSharedLayers or more from its ends. None in a slab thinner than
  // kPrivateMargins margins: there the few private cells save less than the walks they defer
  // cost, in time and in covers held.
  static constexpr std::int64_t kPrivateMargins = 6;
  std::pair<std::int64_t, std::int64_t> private_layers_of(unsigned s) const {
    const auto [begin, end] = slab_range(s);
    const std::int64_t layer = grid_.layer_cells();
    const std::int64_t margin = kSharedLayers + grid_.layer_reach();
    const std::int64_t first = (begin + layer - 1) / layer, last = end / layer;
    if (last - first < kPrivateMargins * margin) return {0, 0};
    return {first + margin, last - margin};
  }
  static bool holds(const std::pair<std::int64_t, std::int64_t>& layers, std::int64_t y) {
    return y >= layers.first && y < layers.second;
  }

  // Whether a walk from another slab may visit cell c (with a claim) during a sweep: c's slab
  // has been swept, or c is no neighbour of a private cell of its slab. Reading the swept flag
  // makes what the slab's worker wrote unclaimed visible.
  bool open_to_all(std::int64_t c) const {
    const auto cells = static_cast<std::int64_t>(cell_count_);
    auto slab = static_cast<unsigned>(c * slab_count_ / cells);
    while (slab_range(slab).first > c) --slab;
    while (slab_range(slab).second <= c) ++slab;
    if (slab_swept_[slab].load()) return true;
    const auto [first, last] = private_layers_of(slab);
    const std::int64_t reach = grid_.layer_reach();
    return first >= last || !holds({first - reach, last + reach}, c / grid_.layer_cells());
  }

  // The last pass, once every slab is swept: resolves the cells left in slab s, with walks that
  // go anywhere and a claim for every visit.
  void resolve_deferred(Worker& w, unsigned slab) {
    const bool adopted = adopted_[slab].exchange(true);
    for (const auto* cells : {adopted ? nullptr : &deferred_[slab], &leftover_[slab]}) {
      if (!cells) continue;
      std::int64_t n = 0;
      for (const std::int64_t c : *cells) {
        if (n++ % kCellsPerProgress == 0) check_progress(w);
        resolve(w, c, grid_.unflatten(c), nullptr);
      }
    }
  }

  std::uint64_t kept_points() const {
    std::uint64_t kept = 0;
    for (const Worker& w : workers_) kept += w.kept;
    return kept;
  }

  void fill_stats(SampleStats& stats) const {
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
  PointSet collect() {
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
    out.positions.resize(static_cast<std::size_t>(total) * D);
    out.times.resize(static_cast<std::size_t>(total));
    if constexpr (V) out.radii.resize(static_cast<std::size_t>(total));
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

  // --- The point store ---------------------------------------------------------------------

  const PointBlock<D, V>& block(std::uint32_t point) const {
    return points_[point >> kPointBlockBits];
  }
  PointBlock<D, V>& block(std::uint32_t point) { return points_[point >> kPointBlockBits]; }
  static std::size_t offset(std::uint32_t point) { return point & (kPointsPerBlock - 1); }
  const double* position(std::uint32_t point) const { return block(point).x + offset(point) * D; }

  // A new point's id in worker w's block (a fresh block when it is full).
  std::uint32_t new_point(Worker& w) {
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

  // With a map: the masks of the parts' frames (level 0 is the cell's, mask_), and the part
  // levels' bound.
  void init_part_masks(const SamplerParams& params) {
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
  const Mask& part_mask(int level) const { return level == 0 ? mask_ : part_masks_[level - 1]; }

  // With a map: cuts every cell into its parts (detail::part_level) and gives each part its
  // bounds of r and its first proposal time; a cell's time is its earliest part's.
  void init_parts() {
    // Each cell's bounds of r, while the parts are made.
    std::unique_ptr<std::pair<double, double>[]> cell_r(new std::pair<double, double>[cell_count_]);
    part_level_.reset(new std::uint8_t[cell_count_]);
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
    first_part_.reset(new std::uint32_t[cell_count_]);
    std::uint64_t parts = 0;
    for (std::uint64_t c = 0; c < cell_count_; ++c) {
      first_part_[c] = static_cast<std::uint32_t>(parts);
      parts += std::uint64_t{1} << (D * part_level_[c]);
      cut_ = cut_ || part_level_[c] > 0;
      if (parts >= kNoPoint) {
        throw Error(ErrorCode::resource_limit, "extent", "more than 2^32 - 2 parts of cells");
      }
    }
    part_time_.reset(new double[parts]);
    state_.reset(new std::uint32_t[parts]);
    head_.reset(new std::uint32_t[parts]);
    part_r_.reset(new std::pair<double, double>[parts]);
    occupied_.reset(new std::uint64_t[cell_count_]);
    cell_rmax_.reset(new float[cell_count_]);
    run_workers([&](Worker& w, unsigned slab) {
      const auto [begin, end] = slab_range(slab);
      for (std::int64_t c = begin; c < end; ++c) {
        if ((c - begin) % kCellsPerProgress == 0) check_progress(w);
        if (concurrent_) claim_[c].store(0, std::memory_order_relaxed);
        occupied_[c] = 0;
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
  static float float_above(double r) {
    float f = static_cast<float>(r);
    if (static_cast<double>(f) < r) f = std::nextafter(f, std::numeric_limits<float>::infinity());
    return f;
  }

  // --- Claims: exclusive visits when several workers run -------------------------------------

  // A visit of cell m writes m and reads its neighbours, so two visits may run at once only when
  // their cells are not neighbours. A worker claims m, then checks that no neighbour is
  // claimed; of two neighbours claimed at once, at least one sees the other (both operations
  // are sequentially consistent) and backs off. A cell's data is written only under its claim,
  // and the claim's release publishes it to the next worker that claims a neighbour.
  bool claim(std::int64_t m, const Index& im) {
    std::uint8_t free = 0;
    if (!claim_[m].compare_exchange_strong(free, 1)) return false;
    bool clear = true;
    grid_.for_each_neighbour(m, im, [&](std::int64_t j, const std::array<double, D>&) {
      clear = clear && (j == m || claim_[j].load() == 0);
    });
    if (!clear) claim_[m].store(0, std::memory_order_release);
    return clear;
  }
  void release(std::int64_t m) { claim_[m].store(0, std::memory_order_release); }

  // After a clash: let the neighbour's visit finish.
  void back_off(Worker& w) {
    ++w.clashes;
    if (stop_.load(std::memory_order_relaxed)) throw Stopped{};
    std::this_thread::yield();
  }

  // --- Resolution ------------------------------------------------------------------------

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

  // Resolves every proposal of cell c that falls before the time limit. The path holds the
  // walk from c towards a local minimum; after resolving one we step back one cell, whose
  // neighbourhood changed only in that minimum's time, instead of walking again from c. With
  // several workers the times read outside a claim may be stale (a cell's time only grows), so
  // the choice is checked again under the claim.
  //
  // `own`, during a sweep with several workers: the slab being swept, or a guest with no cells of
  // its own (adopt). The walk then goes only where open_to_all() allows outside the slab, and a
  // visit skips the claim only on the slab's private cells (SAMPLER.md, "Threads").
  void resolve(Worker& w, std::int64_t c, const Index& ic, const Slab* own) {
    // The path as a length over w.path's storage, which only grows: no call per step.
    std::size_t length = 0;
    push_step(w.path, length, {c, ic});
    while (length > 0) {
      const std::int64_t m = w.path[length - 1].cell;
      const Index im = w.path[length - 1].index;
      // One reading of m's time for the whole step: another worker may change it meanwhile.
      const double tm = time_of(m);
      if (!within_limit(tm)) {
        --length;
        continue;
      }
      std::int64_t rival;
      double rival_time;
      find_rival(m, im, tm, rival, rival_time);
      ++w.scans;
      if (!earlier(m, tm, rival, rival_time)) {
        // m's time is finite, so a later rival exists (ties go to the lower index).
        assert(rival >= 0);
        if (own && !own->holds(rival) && !open_to_all(rival)) {
          // Another slab's cell, which its own sweep may be visiting without a claim.
          own->deferred->push_back(c);
          return;
        }
        push_step(w.path, length, {rival, grid_.unflatten(rival)});
        continue;
      }
      // Only the worker sweeping its slab reads or writes a private cell.
      const bool alone = own && holds(own->private_layers, m / grid_.layer_cells());
      if (concurrent_ && !alone) {
        if (!claim(m, im)) {
          back_off(w);
          continue;
        }
        // Under the claim nobody else changes m or its neighbours: read them again.
        const double held = time_of(m);
        find_rival(m, im, held, rival, rival_time);
        const bool ready = within_limit(held) && earlier(m, held, rival, rival_time);
        if (ready) visit(w, m, im, rival, rival_time);
        release(m);
        if (!ready) continue;
      } else {
        visit(w, m, im, rival, rival_time);
      }
      if (length > 1) --length;
    }
  }

  // The earliest neighbour of m (not m itself), ties broken by cell index. Interior cells take a
  // branchless scan of times alone; only an exact tie with m needs the index order.
  void find_rival(std::int64_t m, const Index& im, double tm, std::int64_t& rival,
                  double& rival_time) const {
    if (grid_.interior(im)) {
      const std::atomic<double>* time = time_.get() + m;
      double best = kInfinity;
      std::int64_t best_delta = 0;
      for (std::int64_t delta : grid_.flat_offsets()) {
        const double t = time[delta].load(std::memory_order_relaxed);
        const bool less = t < best;
        best = less ? t : best;
        best_delta = less ? delta : best_delta;
      }
      if (best != tm) {
        rival = m + best_delta;
        rival_time = best;
        return;
      }
    }
    rival = -1;
    rival_time = kInfinity;
    grid_.for_each_neighbour(m, im, [&](std::int64_t j, const std::array<double, D>&) {
      const double t = time_of(j);
      if (t < rival_time || (t == rival_time && j < rival)) {
        rival = j;
        rival_time = t;
      }
    });
  }

  // Whether a proposal at time t comes before the stop time. Compared as tau = t * v, the very
  // value returned for a kept point, so stopping at a point's returned time keeps that point.
  bool within_limit(double t) const { return t * tau_per_time_ <= tau_limit_; }

  // Whether cell m's next proposal, at time tm, comes before (time, index) of its rival.
  static bool earlier(std::int64_t m, double tm, std::int64_t rival, double rival_time) {
    return tm < rival_time || (tm == rival_time && m < rival);
  }

  // Collects the kept points of cell m and its neighbours as images in m's frame; the
  // neighbours' kept after time `seen` also go to w.fresh_images, `fresh` of them (m's own were
  // applied to its cover when it kept them). Without a map; with one, gather_part().
  template <bool kFilter>
  std::size_t gather(Worker& w, std::int64_t m, const Index& im, double seen,
                     std::size_t& fresh) const {
    static_assert(!V, "with a map, gather_part()");
    std::size_t count = 0;
    fresh = 0;
    std::array<double, D> origin;
    for (int a = 0; a < D; ++a) origin[a] = static_cast<double>(im[a]) * side_[a];
    // Locals, so that the stores to the images do not make the loop reload them.
    Image* const images = w.images.data();
    Image* const fresh_images = w.fresh_images.data();
    PointBlock<D, V>* const* const blocks = points_.chunks();
    const auto add = [&](std::int64_t j, const std::array<double, D>& shift) {
      for (std::uint32_t point = head_[j]; point != kNoPoint;) {
        const PointBlock<D, V>& b = *blocks[point >> kPointBlockBits];
        const std::size_t k = offset(point);
        double x[D];
        for (int a = 0; a < D; ++a) x[a] = b.x[k * D + a] + shift[a] - origin[a];
        Image& image = images[count++];
        for (int a = 0; a < D; ++a) image.x[a] = x[a];
        image.point = point;
        if constexpr (kFilter) {
          // Without a branch (as in gather_part): the buffers hold the whole neighbourhood.
          // Written from the values, not copied from `image`: reading back the stores just
          // made stalls (the copy's wide loads span two of them, which cannot be forwarded).
          Image& copy = fresh_images[fresh];
          for (int a = 0; a < D; ++a) copy.x[a] = x[a];
          copy.point = point;
          fresh += (j != m) & (b.time[k] > seen);
        }
        point = b.next[k];
      }
    };
    add(m, std::array<double, D>{});
    grid_.for_each_neighbour(m, im, add);
    return count;
  }

  // With a map: collects, as images in the frame of the part being visited (w.part, of cell m),
  // the kept points that some point of the part can conflict with: nearer to the part than
  // reach(r_hi, r(y)), r_hi the largest r over the part, with a relative margin of 1e-9 for the
  // rounding of the returned coordinates and of r. Those kept after `seen` by other parts (of m
  // or of its neighbours) also go to w.fresh_images, `fresh` of them; the part's own were
  // applied to its cover when it kept them.
  //
  // Only the parts of m and of its neighbours whose boxes reach within reach(r_hi, r_max) of the
  // part are walked, r_max the largest r of the neighbour's points (cell_rmax_): a point lies in
  // the box of the part that kept it, to the rounding of its coordinates, which the margin
  // covers; the test per point then decides as it would over every point. kCut: some cell is
  // cut into parts (else each cell is its one part, first_part_[c] == c, and the walk is plain).
  template <bool kFilter, bool kCut>
  std::size_t gather_part(Worker& w, std::int64_t m, const Index& im, double seen,
                          std::size_t& fresh) const {
    return sum_rule_ ? gather_part_by<kFilter, kCut, true>(w, m, im, seen, fresh)
                     : gather_part_by<kFilter, kCut, false>(w, m, im, seen, fresh);
  }
  // gather_part() for one rule (kSum: `sum`), so that no point tests it.
  template <bool kFilter, bool kCut, bool kSum>
  std::size_t gather_part_by(Worker& w, std::int64_t m, const Index& im, double seen,
                             std::size_t& fresh) const {
    const auto reach = [](double a, double b) { return rule_reach<kSum>(a, b); };
    std::size_t count = 0;
    fresh = 0;
    Image* const images = w.images.data();
    Image* const fresh_images = w.fresh_images.data();
    PointBlock<D, V>* const* const blocks = points_.chunks();
    const std::array<double, D> origin = w.origin;
    const std::array<double, D> side = w.side;
    // A local: the stores to the images would make the loop reload the worker's.
    const double r_hi = w.r_hi;
    // Inlined at each of its calls: out of line, its captures cost loads and stores per point.
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    // x and y side by side: the same sums, gaps and squares, added in the same order.
    const __m128d origin_xy = _mm_loadu_pd(origin.data()), side_xy = _mm_loadu_pd(side.data());
#endif
    const auto walk = [&](std::uint32_t point, const std::array<double, D>& shift, bool own)
        __attribute__((always_inline)) {
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
      const __m128d shift_xy = _mm_loadu_pd(shift.data());
#endif
      while (point != kNoPoint) {
        const PointBlock<D, V>& b = *blocks[point >> kPointBlockBits];
        const std::size_t k = offset(point);
        // The image's coordinates, written to its slot below.
        double x[D];
        double gap2 = 0;
        int a = 0;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
        const __m128d x_xy = _mm_sub_pd(_mm_add_pd(_mm_loadu_pd(&b.x[k * D]), shift_xy), origin_xy);
        _mm_storeu_pd(x, x_xy);
        gap2 = box_gap2_xy(x_xy, _mm_setzero_pd(), side_xy);
        a = 2;
#endif
        for (; a < D; ++a) {
          x[a] = b.x[k * D + a] + shift[a] - origin[a];
          const double gap = larger(larger(-x[a], x[a] - side[a]), 0.0);
          gap2 += gap * gap;
        }
        const double ry = b.r[k];
        const std::uint32_t id = point;
        point = b.next[k];
        const double r = reach(r_hi, ry);
        // Written in any case and counted when kept, without a branch: whether a point is
        // within reach is a coin toss the branch predictor loses (the buffers hold every
        // point of the neighbourhood, so the slot after the last kept one exists).
        const bool kept = gap2 < r * r * (1 + 1e-9);
        Image& image = images[count];
        for (int a = 0; a < D; ++a) image.x[a] = x[a];
        image.r = ry;
        image.point = id;
        count += kept;
        if constexpr (kFilter) {
          // From the values, not copied from `image` (see gather()).
          Image& copy = fresh_images[fresh];
          for (int a = 0; a < D; ++a) copy.x[a] = x[a];
          copy.r = ry;
          copy.point = id;
          fresh += kept & !own & (b.time[k] > seen);
        }
      }
    };
    // The part's gaps to the cells around its own (0 when the part is the whole cell).
    double gap2_at[D][3];
    if constexpr (kCut) {
      detail::neighbour_gaps2<D>(w.part_lo.data(), side.data(), side_, part_margin_, gap2_at);
    }
    // Cell j, placed next to m as `box` says (its points moved by `shift`); `self`: j is m.
    const auto cell = [&](std::int64_t j, const std::array<double, D>& shift,
                          const NeighbourBox& box, bool self) __attribute__((always_inline)) {
      if constexpr (!kCut) {
        walk(head_[j], shift, j == m);
        return;
      }
      std::uint64_t parts = occupied_[j];
      if (parts == 0) return;
      // reach(r_hi, r(y)) is at most rho for j's points, so none is kept when j's whole box is
      // out of reach (detail::neighbour_gaps2).
      const double rho = reach(r_hi, static_cast<double>(cell_rmax_[j]));
      double gap2 = 0;
      for (int a = 0; a < D; ++a) gap2 += gap2_at[a][box.side[a]];
      if (gap2 > 0 && gap2 >= rho * rho * (1 + 1e-9)) return;
      const std::uint32_t first = first_part_[j];
      const int level = part_level_[j];
      // Cut once, every part of m touches the visited one: parts_near would return them all
      // (skipped in 2D only: in 3D the test measured dearer than the calls it saved).
      if (level > 1 || (level == 1 && !(D == 2 && self))) {
        // The visited part's box in j's frame.
        double lo[D];
        for (int a = 0; a < D; ++a) lo[a] = w.part_lo[a] - box.corner[a];
        parts &= detail::parts_near<D>(level, inverse_side_, lo, side.data(), rho, part_margin_);
      }
      for (; parts != 0; parts &= parts - 1) {
        const std::uint32_t q = first + static_cast<std::uint32_t>(__builtin_ctzll(parts));
        walk(head_[q], shift, q == w.part);
      }
    };
    cell(m, std::array<double, D>{}, NeighbourBox{}, true);
    grid_.for_each_neighbour_offset(
        m, im,
        [&](std::int64_t j, const std::array<double, D>& shift, std::size_t n)
            __attribute__((always_inline)) { cell(j, shift, neighbour_boxes_[n], false); });
    return count;
  }

  // Whether a dart at x (cell frame; with a map, of radius rx) conflicts with a gathered point.
  bool covers_point(const std::array<double, D>& x, double rx, const Image* images,
                    std::size_t count) const {
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    // x and y side by side: the same differences and squares, added in the same order.
    const __m128d x_xy = _mm_loadu_pd(x.data());
#endif
    for (std::size_t n = 0; n < count; ++n) {
      double d2 = 0;
      int a = 0;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
      __m128d d_xy = _mm_sub_pd(x_xy, _mm_loadu_pd(images[n].x.data()));
      d_xy = _mm_mul_pd(d_xy, d_xy);
      d2 = _mm_cvtsd_f64(d_xy) + _mm_cvtsd_f64(_mm_unpackhi_pd(d_xy, d_xy));
      a = 2;
#endif
      for (; a < D; ++a) {
        const double d = x[a] - images[n].x[a];
        d2 += d * d;
      }
      if constexpr (V) {
        const double r = reach(rx, images[n].r);
        if (d2 < r * r) return true;
      } else if (d2 < radius2_) {
        return true;
      }
    }
    return false;
  }

  // True when one exclusion ball contains the whole sub-cell (farthest-corner test; with a map
  // the ball of radius reach(r_lo, r(y)), which every point of the sub-cell conflicts in).
  bool covers_subcell(const Worker& w, const SubCell& s, const Image* images,
                      std::size_t count) const {
    const double size = kLevelSize[s.level];
    const std::array<double, D>& side = frame_side(w);
    for (std::size_t n = 0; n < count; ++n) {
      double far2 = 0;
      for (int a = 0; a < D; ++a) {
        const double lo = s.corner(a) * side[a] - images[n].x[a];
        const double hi = (s.corner(a) + size) * side[a] - images[n].x[a];
        far2 += larger(lo * lo, hi * hi);
      }
      if (far2 < cover_limit(s, images[n])) return true;
    }
    return false;
  }

  // The margin-reduced square of the radius within which a ball contains a sub-cell: R^2, or
  // with a map reach(r_lo, r(y))^2 for the sub-cell's (or cell's) bound r_lo. r_lo is at most
  // r(x) for every x of the sub-cell, and reach() grows with each argument, so a point x within
  // it of y conflicts with y: |x - y| < reach(r(x), r(y)). The relative margin covers the
  // rounding of r(x) and of this product.
  template <typename Bounded>
  double cover_limit(const Bounded& b, const Image& image) const {
    if constexpr (V) {
      const double r = reach(b.r_lo, image.r);
      return r * r * (1.0 - kCoverMargin);
    } else {
      return cover_limit2_;
    }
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

  // Drops from the cover's mask the boxes that one ball contains.
  void clear_ball(const Worker& w, Cover& cover, const Image& image) const {
    if constexpr (V) {
      if (cover.r_lo == kInfinity) return;
      frame_mask(w).clear_within(cover.mask, image.x.data(), cover_limit(cover, image));
    } else {
      mask_.clear_ball(cover.mask, image.x.data());
    }
  }

  // With a map: the bounds of r over the parent and the lower bound of each child (r_lo), from
  // one evaluation of the map per point of the boxes' shared candidate grid
  // (SpacingField::split_bounds). The children's faces are the parent's corner plus 0, half or
  // size in exact dyadic cell units, so each box's faces are the same doubles that bounds() of
  // that box alone would take.
  void split_bounds(const Worker& w, const SubCell& parent, std::array<SubCell, (1 << D)>& children,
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
  std::pair<double, double> cell_bounds(const Index& i) const {
    double lo[D], hi[D];
    for (int a = 0; a < D; ++a) {
      lo[a] = static_cast<double>(i[a]) * side_[a];
      hi[a] = lo[a] + side_[a];
    }
    return field_->bounds(lo, hi);
  }
  void parts_bounds(const Index& i, int level, std::pair<double, double>* r) const {
    constexpr int kMost = detail::SpacingField<D>::kMostGridBoxes;
    static_assert(
        (1 << detail::kMaxPartLevel2d) <= kMost && (1 << detail::kMaxPartLevel3d) <= kMost,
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

  // Resolves proposals of cell m, a local minimum of time, for as long as it stays one: the
  // neighbours do not change meanwhile, so one gather serves them all.
  //
  // Each proposal draws its random numbers from its own stream, keyed by the seed, the cell and
  // the proposal's time. What a proposal does is a function of the points kept before its time
  // (which any valid order has kept by then, and no others) and of its stream, so the output
  // does not depend on the order in which cells are resolved: the points of a saturated run
  // with time <= tau are exactly the output of the same seed stopped at tau. Visits and prunes
  // are order-free too: a visit is a maximal run of a cell's proposals with no neighbour
  // proposal between them, and a prune removes whatever the balls of the points kept so far
  // contain, however the points are grouped.
  void visit(Worker& w, std::int64_t m, const Index& im, std::int64_t rival, double rival_time) {
    if (++w.visits % kVisitsPerProgress == 0) check_progress(w);
    if constexpr (V) {
      visit_parts(w, m, im, rival, rival_time);
    } else {
      // Only points kept since the cover was last pruned can drop more of it. m is locally
      // earliest, so every point kept before its pending proposal is among the images.
      const bool fresh_cell = state_[m] == kFresh;
      std::size_t fresh = 0;
      std::size_t count = fresh_cell ? gather<false>(w, m, im, kInfinity, fresh)
                                     : gather<true>(w, m, im, stored_seen(state_[m]), fresh);
      // The stream of the pending proposal; a proposal that prune() leaves in place continues it.
      const std::uint64_t key = streams_.cell_key(m);
      double drawn = time_of(m);
      SplitMix64 rng = detail::ProposalStreams::at(key, drawn);
      if (!fresh_cell) {
        load_cover(w, state_[m]);
        if (!prune(w, m, fresh, count, rng)) return;
      }
      while (within_limit(time_of(m)) && earlier(m, time_of(m), rival, rival_time)) {
        if (time_of(m) != drawn) {
          drawn = time_of(m);
          rng = detail::ProposalStreams::at(key, drawn);
        }
        if (!propose(w, m, im, m, count, rng)) return;
      }
      // Still active, with a cover (a fresh cell that made no proposal has none).
      if (state_[m] != kFresh) store_cover(w, state_[m]);
    }
  }

  // With a map (SAMPLER.md, "Parts"): resolves the proposals of cell m's parts in time order
  // (ties to the lower part) for as long as m stays locally earliest; m's time is always its
  // earliest part's. A part is resolved as a cell is without a map, by run_part().
  void visit_parts(Worker& w, std::int64_t m, const Index& im, std::int64_t rival,
                   double rival_time) {
    const std::uint32_t first = first_part_[m];
    const int level = part_level_[m];
    if (level == 0) {
      run_part(w, m, im, 0, 0, {kInfinity, 1}, rival, rival_time);
      set_time(m, part_time_[first]);
      return;
    }
    const std::uint32_t parts = std::uint32_t{1} << (D * level);
    for (;;) {
      // The earliest part and the one after it.
      std::uint32_t p = 0, next = parts;
      double tp = part_time_[first], tnext = kInfinity;
      for (std::uint32_t q = 1; q < parts; ++q) {
        const double t = part_time_[first + q];
        if (t < tp) {
          tnext = tp;
          next = p;
          tp = t;
          p = q;
        } else if (t < tnext) {
          tnext = t;
          next = q;
        }
      }
      if (!within_limit(tp) || !earlier(m, tp, rival, rival_time)) {
        set_time(m, tp);
        return;
      }
      run_part(w, m, im, level, p, {tnext, next}, rival, rival_time);
      // Only p's time changed. When the cell cannot go on, its time is the earlier of p's and
      // the next part's, and needs no scan.
      const double t = part_time_[first + p];
      const double earliest = std::min(t, tnext);
      if (!within_limit(earliest) || !earlier(m, earliest, rival, rival_time)) {
        set_time(m, earliest);
        return;
      }
    }
  }

  // Resolves proposals of part p of cell m for as long as it stays earlier than the cell's other
  // parts (the earliest of which is `after`: time and part) and the cell stays locally earliest:
  // meanwhile nothing near it changes, so one gather serves them all.
  void run_part(Worker& w, std::int64_t m, const Index& im, int level, std::uint32_t p,
                std::pair<double, std::uint32_t> after, std::int64_t rival, double rival_time) {
    const std::uint32_t u = first_part_[m] + p;
    // The part's frame, its box as parts_bounds() takes it.
    for (int a = 0; a < D; ++a) {
      w.side[a] = side_[a] * kLevelSize[level];
      w.part_lo[a] = static_cast<double>(detail::part_index(p, level, a)) * w.side[a];
      w.origin[a] = static_cast<double>(im[a]) * side_[a] + w.part_lo[a];
    }
    w.volume = cell_volume_ * kLevelMeasure[level];
    w.mask = &part_mask(level);
    w.r_lo = part_r_[u].first;
    w.r_hi = part_r_[u].second;
    w.part = u;
    const bool fresh_part = state_[u] == kFresh;
    std::size_t fresh = 0;
    std::size_t count;
    if (fresh_part) {
      count = cut_ ? gather_part<false, true>(w, m, im, kInfinity, fresh)
                   : gather_part<false, false>(w, m, im, kInfinity, fresh);
    } else {
      const double seen = stored_seen(state_[u]);
      count = cut_ ? gather_part<true, true>(w, m, im, seen, fresh)
                   : gather_part<true, false>(w, m, im, seen, fresh);
    }
    const std::uint64_t key = streams_.part_key(m, p, level);
    double drawn = part_time_[u];
    SplitMix64 rng = detail::ProposalStreams::at(key, drawn);
    if (!fresh_part) {
      load_cover(w, state_[u]);
      if (!prune(w, u, fresh, count, rng)) return;
    }
    const auto ahead = [&](double t) {
      return t < after.first || (t == after.first && p < after.second);
    };
    while (within_limit(part_time_[u]) && earlier(m, part_time_[u], rival, rival_time) &&
           ahead(part_time_[u])) {
      if (part_time_[u] != drawn) {
        drawn = part_time_[u];
        rng = detail::ProposalStreams::at(key, drawn);
      }
      if (!propose(w, m, im, u, count, rng)) return;
    }
    if (state_[u] != kFresh) store_cover(w, state_[u]);
  }

  // Moves unit u's next proposal on by Exp(rate).
  void advance_time(std::int64_t u, double rate, SplitMix64& rng) {
    assert(rate > 0 && state_[u] != kDone);
    set_unit_time(u, detail::ProposalStreams::next_time(unit_time(u), rate, rng));
  }

  // Drops the sub-cells of unit u's cover that a single ball now contains (points kept since
  // the cover was last refined). The pending proposal was drawn on the old cover: it falls in
  // the dropped part with probability |dropped| / |old|, and then it is a wasted dart (exact
  // thinning). Returns whether the unit is still active. `count` is the number of gathered
  // images (every ball that reaches the unit), fresh ones included.
  bool prune(Worker& w, std::int64_t u, std::size_t fresh, std::size_t count, SplitMix64& rng) {
    const std::uint32_t slot = state_[u];
    Cover& cover = *w.cover;
    cover.seen = unit_time(u);
    if (fresh == 0) return true;
    for (std::size_t n = 0; n < fresh; ++n) clear_ball(w, cover, w.fresh_images[n]);
    std::vector<SubCell>& tail = cover.tail;
    std::size_t kept = 0;
    for (const SubCell& s : tail) {
      if (!covers_subcell(w, s, w.fresh_images.data(), fresh)) tail[kept++] = s;
    }
    shrink_tail(w, tail, kept);
    const double old_measure = cover.measure;
    double measure = update_measure(cover);
    if constexpr (kEagerGate != 0) {
      if (cover.boxes != 0 && cover.boxes <= eager_gate(w) &&
          split_corner_covered(w, cover, count)) {
        measure = update_measure(cover);
      }
    } else {
      (void)count;
    }
    if (measure == old_measure) return true;
    if (measure == 0) {
      finish(w, u, slot);
      return false;
    }
    thin(w, u, old_measure, measure, rng);
    return true;
  }

  // The pending proposal of unit u was drawn on a cover of volume old_measure that has shrunk to
  // new_measure: it lands in the removed part with probability 1 - new/old, is then wasted,
  // and the next proposal follows at rate new_measure.
  void thin(Worker& w, std::int64_t u, double old_measure, double new_measure, SplitMix64& rng) {
    if (new_measure < old_measure && rng.uniform() * old_measure >= new_measure) {
      ++w.darts;
      advance_time(u, new_measure * frame_volume(w), rng);
    }
  }

  // Resolves the next proposal of unit u (cell m, or one of its parts); returns whether the unit
  // is still active.
  bool propose(Worker& w, std::int64_t m, const Index& im, std::int64_t u, std::size_t& count,
               SplitMix64& rng) {
    ++w.darts;
    const std::uint32_t tag = state_[u];
    // The sub-cell the dart lands in: the whole cell, a box of the mask or one of the tail.
    SubCell hit{};
    std::size_t tail_hit = kNoTail;
    if (tag != kFresh) {
      const Cover& cover = *w.cover;
      const std::vector<SubCell>& tail = cover.tail;
      const std::uint64_t boxes = cover.boxes;
      const double mask_measure = static_cast<double>(boxes) * kLevelMeasure[kMaskLevel];
      assert(cover.measure > 0 && (boxes > 0 || !tail.empty()));
      double r = rng.uniform() * cover.measure;
      if (r < mask_measure || tail.empty()) {
        // r / box measure is uniform on [0, boxes): the box is the k-th one set.
        const std::uint64_t k = std::min(static_cast<std::uint64_t>(r * Mask::kBoxes), boxes - 1);
        hit = box(Mask::select_bit(cover.mask, k));
      } else {
        r -= mask_measure;
        tail_hit = tail.size() - 1;
        for (std::size_t s = 0; s < tail.size(); ++s) {
          r -= kLevelMeasure[tail[s].level];
          if (r < 0) {
            tail_hit = s;
            break;
          }
        }
        hit = tail[tail_hit];
      }
    }
    std::array<double, D> local;
    const double size = kLevelSize[hit.level];
    const std::array<double, D>& side = frame_side(w);
    for (int a = 0; a < D; ++a) local[a] = (hit.corner(a) + size * rng.uniform()) * side[a];

    bool kept;
    if constexpr (V) {
      // r of the dart at the coordinates it would be returned with; none where the density is 0.
      const std::array<double, 3> x = to_box(w, im, local);
      const double rx = field_->radius_at(x.data());
      kept = rx != kInfinity && !covers_point(local, rx, w.images.data(), count) &&
             keep(w, m, u, x, rx, count);
    } else {
      kept = !covers_point(local, 0, w.images.data(), count) &&
             keep(w, m, u, to_box(w, im, local), 0, count);
    }
    if (kept) return refine_after_keep(w, m, im, u, count, rng);

    // Wasted dart: refine the hit sub-cell and draw the next proposal on the new cover.
    std::uint32_t slot = tag;
    if (tag == kFresh) {
      slot = activate(w, u, count);
      // The box the dart fell in, unless one ball contains it (then the mask has dropped it).
      const std::uint32_t index = frame_mask(w).box_of(local.data());
      hit = box(index);
    }
    Cover& cover = *w.cover;
    std::vector<SubCell>& tail = cover.tail;
    std::uint64_t* mask = cover.mask;
    bool refine = true;
    if (hit.level == kMaskLevel) {
      const std::uint32_t index = box_index(hit);
      const std::uint64_t bit = std::uint64_t{1} << (index % 64);
      refine = (mask[index / 64] & bit) != 0;
      mask[index / 64] &= ~bit;
    } else {
      tail[tail_hit] = tail.back();
      tail.pop_back();
      --w.live_subcells;
    }
    if (refine) {
      if (hit.level < kMaxLevel) {
        split(w, hit, w.images.data(), count, V && D == 2 ? kEagerLevelsMap2 : kEagerLevels, tail);
      } else {
        ++w.dropped;
      }
    }
    const double measure = update_measure(cover);
    if (measure == 0) {
      finish(w, u, slot);
      return false;
    }
    advance_time(u, measure * frame_volume(w), rng);
    return true;
  }

  // Gives fresh unit u its first cover: the mask of boxes that no single ball of the `count`
  // gathered points contains, and an empty tail.
  std::uint32_t activate(Worker& w, std::int64_t u, std::size_t count) {
    const std::uint32_t slot = acquire_cover(w);
    state_[u] = slot;
    if constexpr (D == 2) {
      w.cover = &covers_[slot];
    } else {
      w.cover = &w.unpacked;
    }
    Cover& cover = *w.cover;
    for (std::uint64_t& word : cover.mask) word = Mask::kFullWord;
    cover.tail.clear();
    if constexpr (V) cover.r_lo = w.r_lo;
    for (std::size_t n = 0; n < count; ++n) clear_ball(w, cover, w.images[n]);
    // u is locally earliest: every point kept before its proposal is among the images.
    cover.seen = unit_time(u);
    return slot;
  }

  // The most boxes a mask may hold for prune() to call split_corner_covered(); 0: never.
  static constexpr std::uint32_t kEagerGate =
      V ? (D == 3 ? kEagerBoxesMap3 : kEagerBoxesMap2) : (D == 3 ? kEagerBoxes : 0);
  // With a map in 3D a part whose side is at least twice its bound r_lo (the cut stops at
  // level 2, SAMPLER.md "Parts") holds many points, and its boxes need several balls together:
  // there more boxes are worth splitting (kEagerBoxesCoarse3).
  std::uint32_t eager_gate(const Worker& w) const {
    if constexpr (V && D == 3) {
      double side = w.side[0];
      for (int a = 1; a < D; ++a) side = std::min(side, w.side[a]);
      if (side >= 2 * w.r_lo) return kEagerBoxesCoarse3;
    }
    (void)w;
    return kEagerGate;
  }
  // Splits the boxes left in the mask whose 2^D corners the gathered balls all cover (no single
  // ball contains them, or the mask would have dropped them) as a wasted dart in them would, and
  // returns whether there were any. Such a box is mostly covered by several balls together, and
  // late in a cell's life most wasted darts land in one. Early on a ball kept later usually drops
  // the box for nothing, so prune() calls this only once a mask is down to a few boxes
  // (SAMPLER.md, "Covers"). No second level (budget 0): children with covered corners go to the
  // tail, where later balls drop many of them, rather than being split at once. With a map the
  // unit is a part, its mask in the part's frame, and a corner counts as covered within
  // reach(r_lo, r(y)) of the part's bound, as clear_ball() takes a ball: this only picks which
  // boxes to split; split() decides what to drop with its own bounds.
  bool split_corner_covered(Worker& w, Cover& cover, std::size_t count) {
    const Mask& mask = frame_mask(w);
    if constexpr (V) {
      if (cover.r_lo == kInfinity) return false;
    }
    typename Mask::Corners corners;
    if (!mask.begin_corners(cover.mask, corners)) return false;
    for (std::size_t n = 0; n < count; ++n) {
      double limit2 = radius2_;
      if constexpr (V) {
        const double r = reach(cover.r_lo, w.images[n].r);
        limit2 = r * r;
      }
      mask.add_corners(corners, w.images[n].x.data(), limit2);
    }
    std::uint64_t covered[kMaskWords];
    if (!Mask::corner_boxes(corners, cover.mask, covered)) return false;
    for (int word = 0; word < kMaskWords; ++word) {
      for (std::uint64_t bits = covered[word]; bits != 0; bits &= bits - 1) {
        const int bit = __builtin_ctzll(bits);
        cover.mask[word] &= ~(std::uint64_t{1} << bit);
        split(w, box(static_cast<std::uint32_t>(64 * word + bit)), w.images.data(), count, 0,
              cover.tail);
      }
    }
    return true;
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

  // Recounts the cover's boxes and its volume, in cell volumes, from its mask and tail.
  static double update_measure(Cover& cover) {
    int boxes = 0;
    for (const std::uint64_t word : cover.mask) boxes += Mask::popcount(word);
    assert(boxes <= Mask::kBoxes);
    cover.boxes = static_cast<std::uint32_t>(boxes);
    double measure = boxes * kLevelMeasure[kMaskLevel];
    for (const SubCell& s : cover.tail) measure += kLevelMeasure[s.level];
    cover.measure = measure;
    return measure;
  }

  // Splits `parent` into its 2^D children. A child inside one ball is dropped; a child with a
  // free corner holds free space and is kept; a child whose corners are all covered, but by no
  // single ball, is likely covered by several balls together and is split again at once (up to
  // `budget` more levels) rather than waiting for a wasted dart to land in it, which is where
  // most darts of a plain implementation go. Only the balls that reach into `parent` are
  // passed on to its children.
  void split(Worker& w, const SubCell& parent, const Image* images, std::size_t count, int budget,
             std::vector<SubCell>& cover) {
    ++w.splits;
    const int level = parent.level + 1;
    const double half = kLevelSize[level];
    Image* near = w.scratch.data() + scratch_slot(level) * w.images.size();
    // With a map: the bounds of r over the parent, and each child's lower bound (SubCell::r_lo).
    [[maybe_unused]] std::pair<double, double> parent_bounds;
    [[maybe_unused]] std::array<SubCell, (1 << D)> children;
    if constexpr (V) {
      for (int child = 0; child < (1 << D); ++child) {
        SubCell& s = children[child];
        s.level = static_cast<std::uint32_t>(level);
        for (int a = 0; a < D; ++a) s.lo[a] = parent.lo[a] + ((child >> a) & 1) * child_step(level);
      }
      split_bounds(w, parent, children, parent_bounds);
    }
    const std::array<double, D>& side = frame_side(w);
    double parent_lo[D], parent_hi[D];
    for (int a = 0; a < D; ++a) {
      parent_lo[a] = parent.corner(a) * side[a];
      parent_hi[a] = (parent.corner(a) + 2 * half) * side[a];
    }
    std::size_t near_count = 0;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    // x and y side by side: the same gaps and squares, summed in the same order.
    const __m128d lo_xy = _mm_loadu_pd(parent_lo), hi_xy = _mm_loadu_pd(parent_hi);
#endif
    for (std::size_t n = 0; n < count; ++n) {
      double near2 = 0;
      int a = 0;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
      near2 = box_gap2_xy(_mm_loadu_pd(images[n].x.data()), lo_xy, hi_xy);
      a = 2;
#endif
      for (; a < D; ++a) {
        const double d =
            larger(larger(parent_lo[a] - images[n].x[a], images[n].x[a] - parent_hi[a]), 0.0);
        near2 += d * d;
      }
      // Only a ball that some point of the parent can conflict in matters to its children.
      double reach2 = radius2_;
      if constexpr (V) {
        const double r = reach(parent_bounds.second, images[n].r);
        reach2 = r * r;
      }
      // Copied in any case and counted when near, without a branch (as in gather_part).
      near[near_count] = images[n];
      near_count += near2 < reach2;
    }
    // The children's corners form a 3^D lattice with coordinates grid[a][digit]. For every
    // ball, without branches: which lattice points it covers, and which children it contains
    // (farthest corner inside).
    double grid[D][3];
    for (int a = 0; a < D; ++a) {
      for (int digit = 0; digit < 3; ++digit) {
        grid[a][digit] = (parent.corner(a) + digit * half) * side[a];
      }
    }
    std::uint32_t covered = 0;  // bit k: lattice point k is covered
    std::uint32_t inside = 0;   // bit c: child c lies inside one ball
    std::uint32_t* ball_covers = w.lattice_masks.data() + scratch_slot(level) * w.images.size();
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    // With a map, the bounds of children 2 r and 2 r + 1 side by side (see below).
    [[maybe_unused]] __m128d child_lo[1 << (D - 1)];
    if constexpr (V) {
      for (int rest = 0; rest < (1 << (D - 1)); ++rest) {
        child_lo[rest] = _mm_set_pd(children[2 * rest + 1].r_lo, children[2 * rest].r_lo);
      }
    }
#endif
    for (std::size_t n = 0; n < near_count; ++n) {
      // With a map a lattice point counts as covered within the ball of the parent's lower bound
      // (a heuristic, and a necessary condition for the pair test: a smaller ball only skips
      // pairs), and a child as inside with its own bound.
      double lattice2 = radius2_;
      if constexpr (V) {
        const double r = reach(parent_bounds.first, near[n].r);
        lattice2 = r * r;
      }
      std::uint32_t mine = 0;  // the lattice points this ball covers
      double d2[D][3];
      for (int a = 0; a < D; ++a) {
        for (int digit = 0; digit < 3; ++digit) {
          const double d = grid[a][digit] - near[n].x[a];
          d2[a][digit] = d * d;
        }
      }
      // Lattice point k = i + 3 j (+ 9 l) at squared distance (d2x[i] + d2y[j]) (+ d2z[l]): the
      // nine x-y sums once, then a flat loop over the planes (the same sums, so the same bits,
      // as adding the axes per point). With SSE2 two points at a time: the same additions and
      // comparisons, lane by lane; the tenth lane (+inf) covers nothing.
      alignas(16) double xy[10];
      for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 3; ++i) xy[3 * j + i] = d2[0][i] + d2[1][j];
      }
      xy[9] = kInfinity;
      constexpr int kPlanes = D == 2 ? 1 : 3;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
      const __m128d limit = _mm_set1_pd(lattice2);
      for (int l = 0; l < kPlanes; ++l) {
        const __m128d z = _mm_set1_pd(D == 2 ? 0.0 : d2[D - 1][l]);
        for (int k = 0; k < 10; k += 2) {
          const __m128d sum = D == 2 ? _mm_load_pd(xy + k) : _mm_add_pd(_mm_load_pd(xy + k), z);
          const auto bits = static_cast<std::uint32_t>(_mm_movemask_pd(_mm_cmplt_pd(sum, limit)));
          mine |= bits << (9 * l + k);
        }
      }
#else
      for (int l = 0; l < kPlanes; ++l) {
        for (int k = 0; k < 9; ++k) {
          const double sum = D == 2 ? xy[k] : xy[k] + d2[D - 1][l];
          mine |= static_cast<std::uint32_t>(sum < lattice2) << (9 * l + k);
        }
      }
#endif
      covered |= mine;
      ball_covers[n] = mine;
      // A child's farthest corner: per axis the larger of its two faces' squared distances.
      alignas(16) double far[D][2];
      for (int a = 0; a < D; ++a) {
        for (int bit = 0; bit < 2; ++bit) far[a][bit] = larger(d2[a][bit], d2[a][bit + 1]);
      }
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
      if constexpr (!V) {
        // Children 2 r and 2 r + 1 (x bit 0 and 1) side by side, one limit for all.
        const __m128d along_x = _mm_load_pd(far[0]);
        const __m128d limit = _mm_set1_pd(cover_limit2_);
        for (int rest = 0; rest < (1 << (D - 1)); ++rest) {
          __m128d sum = _mm_add_pd(along_x, _mm_set1_pd(far[1][rest & 1]));
          if constexpr (D == 3) sum = _mm_add_pd(sum, _mm_set1_pd(far[D - 1][rest >> 1]));
          const auto bits = static_cast<std::uint32_t>(_mm_movemask_pd(_mm_cmplt_pd(sum, limit)));
          inside |= bits << (2 * rest);
        }
        continue;
      } else {
        // The same pairs, each child with its own limit: cover_limit()'s max or mean of the
        // child's bound and this ball's r, squared and reduced, lane by lane (the same bits).
        const __m128d along_x = _mm_load_pd(far[0]);
        const __m128d ry = _mm_set1_pd(near[n].r);
        for (int rest = 0; rest < (1 << (D - 1)); ++rest) {
          const __m128d r = sum_rule_ ? _mm_mul_pd(_mm_set1_pd(0.5), _mm_add_pd(child_lo[rest], ry))
                                      : _mm_max_pd(ry, child_lo[rest]);
          const __m128d limit = _mm_mul_pd(_mm_mul_pd(r, r), _mm_set1_pd(1.0 - kCoverMargin));
          __m128d sum = _mm_add_pd(along_x, _mm_set1_pd(far[1][rest & 1]));
          if constexpr (D == 3) sum = _mm_add_pd(sum, _mm_set1_pd(far[D - 1][rest >> 1]));
          const auto bits = static_cast<std::uint32_t>(_mm_movemask_pd(_mm_cmplt_pd(sum, limit)));
          inside |= bits << (2 * rest);
        }
        continue;
      }
#endif
      for (int child = 0; child < (1 << D); ++child) {
        double far2 = 0;
        for (int a = 0; a < D; ++a) far2 += far[a][(child >> a) & 1];
        double limit2 = cover_limit2_;
        if constexpr (V) limit2 = cover_limit(children[child], near[n]);
        inside |= static_cast<std::uint32_t>(far2 < limit2) << child;
      }
    }
    for (int child = 0; child < (1 << D); ++child) {
      if ((inside >> child) & 1) continue;
      if constexpr (V) {
        // The density is 0 on the whole child: no dart there can be kept.
        if (children[child].r_lo == kInfinity) continue;
      }
      const bool all_covered = (covered & kChildCorners[child]) == kChildCorners[child];
      if (all_covered && inside_two_balls(w, parent, child, V ? children[child] : parent, near,
                                          ball_covers, near_count)) {
        continue;
      }
      // All corners covered but no single ball: probably inside several balls together.
      if (all_covered && budget > 0 && level < kMaxLevel) {
        SubCell s;
        if constexpr (V) {
          s = children[child];
        } else {
          s.level = level;
          for (int a = 0; a < D; ++a) {
            s.lo[a] = parent.lo[a] + ((child >> a) & 1) * child_step(level);
          }
        }
        split(w, s, near, near_count, budget - 1, cover);
      } else {
        push_child(w, parent, child, cover);
        if constexpr (V) cover.back() = children[child];
      }
    }
    w.peak_subcells = std::max(w.peak_subcells, w.live_subcells);
  }

  // Whether two of the balls reaching into `parent` together contain its child: tried only for
  // pairs that between them cover all of the child's corners (a necessary condition). Children
  // like these lie along the seam where two balls' spheres cross inside the covered region;
  // without this test they would be split again and again towards the seam.
  // With a map, `bound` is the child with its bound of r.
  bool inside_two_balls(const Worker& w, const SubCell& parent, int child,
                        [[maybe_unused]] const SubCell& bound, const Image* near,
                        const std::uint32_t* ball_covers, std::size_t near_count) {
    const std::uint32_t corners = kChildCorners[child];
    const double half = kLevelSize[parent.level + 1];
    const std::array<double, D>& side = frame_side(w);
    double lo[D], hi[D];
    for (int a = 0; a < D; ++a) {
      lo[a] = (parent.corner(a) + ((child >> a) & 1) * half) * side[a];
      hi[a] = (parent.corner(a) + (((child >> a) & 1) + 1) * half) * side[a];
    }
    for (std::size_t i = 0; i < near_count; ++i) {
      if ((ball_covers[i] & corners) == 0) continue;
      for (std::size_t j = i + 1; j < near_count; ++j) {
        if (((ball_covers[i] | ball_covers[j]) & corners) != corners) continue;
        bool inside;
        if constexpr (V) {
          // Unequal balls: the radii the child's bound gives each (the test holds for any two).
          inside = detail::box_inside_two_balls<D>(lo, hi, near[i].x.data(), near[j].x.data(),
                                                   cover_limit(bound, near[i]),
                                                   cover_limit(bound, near[j]));
        } else {
          inside = detail::box_inside_two_balls<D>(lo, hi, near[i].x.data(), near[j].x.data(),
                                                   cover_limit2_);
        }
        if (inside) return true;
      }
    }
    return false;
  }

  void push_child(Worker& w, const SubCell& parent, int child, std::vector<SubCell>& cover) {
    SubCell s;
    s.level = parent.level + 1;
    for (int a = 0; a < D; ++a) {
      s.lo[a] = parent.lo[a] + ((child >> a) & 1) * child_step(s.level);
    }
    cover.push_back(s);
    ++w.live_subcells;
  }

  // The box coordinates that a point at `local` in cell im (with a map, in the part w visits) is
  // returned with.
  std::array<double, 3> to_box(const Worker& w, const Index& im,
                               const std::array<double, D>& local) const {
    std::array<double, 3> x{};
    for (int a = 0; a < D; ++a) {
      x[a] = frame_origin(w, im, a) + local[a];
      // The last cell's far face rounds to the extent; the box is half-open.
      if (x[a] >= extent_[a]) x[a] = std::nextafter(extent_[a], 0.0);
      if (x[a] < 0) x[a] = 0;
    }
    return x;
  }

  // Keeps the proposal at box coordinates x (with a map, of radius rx) of unit u in cell m unless
  // the check on the returned coordinates finds a neighbour it conflicts with (rounding; see the
  // header). Returns whether it was kept.
  bool keep(Worker& w, std::int64_t m, std::int64_t u, const std::array<double, 3>& x, double rx,
            std::size_t count) {
    for (std::size_t n = 0; n < count; ++n) {
      const double* p = position(w.images[n].point);
      // box_distance2()'s kernel, inline with the dimension fixed.
      const double d2 = detail::point_distance2(D, params_.extent, periodic_, x.data(), p);
      if constexpr (V) {
        const double r = reach(rx, w.images[n].r);
        if (d2 < r * r) return false;
      } else if (d2 < radius2_) {
        return false;
      }
    }
    const std::uint32_t point = new_point(w);
    PointBlock<D, V>& b = block(point);
    const std::size_t k = offset(point);
    for (int a = 0; a < D; ++a) b.x[k * D + a] = x[a];
    b.time[k] = unit_time(u);
    // A unit keeps its points in time order (its list is newest first).
    assert(head_[u] == kNoPoint || block(head_[u]).time[offset(head_[u])] < unit_time(u));
    b.next[k] = head_[u];
    head_[u] = point;
    if constexpr (V) {
      b.r[k] = rx;
      // gather_part() relies on this: a point lies in its part's box up to the margin.
      assert([&] {
        for (int a = 0; a < D; ++a) {
          if (!(x[a] >= w.origin[a] - part_margin_[a] &&
                x[a] <= w.origin[a] + w.side[a] + part_margin_[a])) {
            return false;
          }
        }
        return true;
      }());
      // The part now holds a point, and the cell's bound of its points' r may rise.
      occupied_[m] |= std::uint64_t{1} << (static_cast<std::uint32_t>(u) - first_part_[m]);
      cell_rmax_[m] = std::max(cell_rmax_[m], float_above(rx));
    }
    return true;
  }

  // After unit u of cell m kept a point (the head of its list): the point joins the images, the
  // cover loses what its ball contains (a fresh unit gets its first cover), and the next proposal
  // follows at the rate of what is left. Returns whether the unit is still active.
  bool refine_after_keep(Worker& w, std::int64_t m, const Index& im, std::int64_t u,
                         std::size_t& count, SplitMix64& rng) {
    // Without a map u is m; indexed by u, the uniform 3D engine took 0.5 % more instructions.
    const std::uint32_t point = head_[V ? u : m];
    const double* p = position(point);
    Image& image = w.images[count++];
    for (int a = 0; a < D; ++a) image.x[a] = p[a] - frame_origin(w, im, a);
    if constexpr (V) image.r = block(point).r[offset(point)];
    image.point = point;
    std::uint32_t slot = state_[u];
    if (slot == kFresh) {
      slot = activate(w, u, count);
    } else {
      clear_ball(w, *w.cover, image);
      std::vector<SubCell>& tail = w.cover->tail;
      std::size_t kept = 0;
      for (const SubCell& s : tail) {
        if (!covers_subcell(w, s, &image, 1)) tail[kept++] = s;
      }
      shrink_tail(w, tail, kept);
    }
    // Every point kept up to this one was tested against this cover: at a visit's start
    // (prune) or when it was kept here.
    w.cover->seen = unit_time(u);
    const double measure = update_measure(*w.cover);
    if (measure == 0) {
      finish(w, u, slot);
      return false;
    }
    advance_time(u, measure * frame_volume(w), rng);
    return true;
  }

  // Unit u has no free space left: its cover goes back and it proposes no more.
  void finish(Worker& w, std::int64_t u, std::uint32_t slot) {
    release_cover(w, slot);
    state_[u] = kDone;
    set_unit_time(u, kInfinity);
  }

  // Cuts a tail down to its first `kept` sub-cells. Splits grow tails by doubling and prunes
  // shrink them, so a 2D slot's tail far below its capacity gives the rest back. A 3D tail is the
  // unpacked cover's, whose buffer serves every visit, and its slot stores only what is left.
  static void shrink_tail(Worker& w, std::vector<SubCell>& tail, std::size_t kept) {
    w.live_subcells -= tail.size() - kept;
    tail.resize(kept);
    if (D == 2 && tail.capacity() > 2 * kept + 4) tail.shrink_to_fit();
  }

  // --- Cover slots: 2D as they are, 3D packed (StoredCover) -------------------------------

  // Makes slot's cover the working one (w.cover).
  void load_cover(Worker& w, std::uint32_t slot) {
    if constexpr (D == 2) {
      w.cover = &covers_[slot];
    } else {
      covers_[slot].unpack(w.unpacked, kLevelMeasure[kMaskLevel], kLevelMeasure.data());
      if constexpr (V) w.unpacked.r_lo = w.r_lo;
      w.cover = &w.unpacked;
    }
  }
  // Keeps the working cover in its slot when the visit ends (3D: packs it).
  void store_cover(Worker& w, std::uint32_t slot) {
    if constexpr (D == 3) covers_[slot].pack(*w.cover);
  }
  // The slot's `seen` (3D: rounded down).
  double stored_seen(std::uint32_t slot) const {
    if constexpr (D == 2) {
      return covers_[slot].seen;
    } else {
      return covers_[slot].seen();
    }
  }

  // Cover slots: each worker keeps a list of free ones; beyond two chunks' worth it hands a
  // chunk back to the shared pool, and it takes from the pool before it adds a chunk, so the
  // store never holds more than the live covers and a few chunks per worker.
  std::uint32_t acquire_cover(Worker& w) {
    if (w.free_covers.empty()) {
      std::lock_guard<std::mutex> lock(pool_mutex_);
      const std::size_t take = std::min(pooled_covers_.size(), kCoversPerChunk);
      w.free_covers.assign(pooled_covers_.end() - static_cast<std::ptrdiff_t>(take),
                           pooled_covers_.end());
      pooled_covers_.resize(pooled_covers_.size() - take);
    }
    if (w.free_covers.empty()) {
      const std::uint32_t first = covers_.add_chunk();
      if (first == covers_.kFull) {
        throw Error(ErrorCode::resource_limit, "extent", "too many cells hold a cover");
      }
      for (std::size_t k = kCoversPerChunk; k-- > 0;) {
        w.free_covers.push_back(first + static_cast<std::uint32_t>(k));
      }
    }
    const std::uint32_t slot = w.free_covers.back();
    w.free_covers.pop_back();
    return slot;
  }

  void release_cover(Worker& w, std::uint32_t slot) {
    std::vector<SubCell>& tail = w.cover->tail;
    w.live_subcells -= tail.size();
    if constexpr (D == 2) {
      // A released slot keeps a small buffer for reuse; large ones go back to the heap.
      if (tail.capacity() > kKeptCoverCapacity) {
        std::vector<SubCell>().swap(tail);
      } else {
        tail.clear();
      }
    } else {
      tail.clear();
      covers_[slot].release();
    }
    w.free_covers.push_back(slot);
    if (w.free_covers.size() > 2 * kCoversPerChunk) {
      std::lock_guard<std::mutex> lock(pool_mutex_);
      const auto from = w.free_covers.end() - static_cast<std::ptrdiff_t>(kCoversPerChunk);
      // Slots that take the pool past its highest size are those of a front of live covers
      // that has shrunk beyond its usual ebb and flow (at the sweep's end): they may wait long
      // for a cell, so their kept buffers go back to the heap. The ebb and flow itself rarely
      // sets a new high, and keeps its buffers.
      if constexpr (D == 2) {
        if (pooled_covers_.size() + kCoversPerChunk > pool_high_) {
          pool_high_ = pooled_covers_.size() + kCoversPerChunk;
          for (auto id = from; id != w.free_covers.end(); ++id) {
            std::vector<SubCell>().swap(covers_[*id].tail);
          }
        }
      }
      pooled_covers_.insert(pooled_covers_.end(), from, w.free_covers.end());
      w.free_covers.erase(from, w.free_covers.end());
    }
  }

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
  std::unique_ptr<float[]> cell_rmax_;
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
