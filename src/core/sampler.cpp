// The engine of the exact linear-time Poisson-disk sampler (Jones & Karger 2011, generalised
// to periodic and bounded boxes in 2D and 3D): the resolution order, visits, darts and the
// covers of the cells' free regions. Public interface and guarantees:
// include/pdsgen/sampler.h. The method and the exactness argument: SAMPLER.md in this folder,
// whose steps the comments below name (thinning, local order, order independence, the bounded
// departure, rounding of the output).
#include <pdsgen/error.h>
#include <pdsgen/rng.h>
#include <pdsgen/sampler.h>

#include "box_mask.h"
#include "cell_grid.h"
#include "cover_geometry.h"
#include "proposal_streams.h"
#include "sampler_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <memory>
#include <string>

namespace pdsgen {

namespace {

using detail::cells_per_axis;
using detail::expected_points;

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Sub-cells stop splitting at this level (side 2^-kMaxLevel of the cell): the bounded departure.
constexpr int kMaxLevel = 32;
constexpr double kFixedUnit = 0x1.0p-32;  // 2^-kMaxLevel
// Sub-cells are dropped when their farthest corner is nearer than R * sqrt(1 - kCoverMargin).
constexpr double kCoverMargin = 1e-12;
// How many levels below the hit sub-cell a wasted dart may split at once (see split()).
// Measured with callgrind and CPU time over 0 to 4: 0 needs the fewest instructions, 1 about
// 6 % more but 20 % fewer visits (the part that misses the cache on large grids); 2 or more
// cost more of both.
constexpr int kEagerLevels = 1;
// Released cover slots keep buffers up to this many sub-cells.
constexpr std::size_t kKeptCoverCapacity = 16;
// How often sample() calls its progress callback: every so many cells swept or initialised,
// and every so many visits (the first cells' resolution can reach most of a 3D grid, seconds
// of work without a new cell swept). A few thousand of either take about a millisecond.
constexpr std::int64_t kCellsPerProgress = 4096;
constexpr std::uint64_t kVisitsPerProgress = 1024;
// Cover state of a cell; other values index the cell's cover slot.
constexpr std::uint32_t kFresh = 0xffffffffu;    // active, cover = the whole cell
constexpr std::uint32_t kDone = 0xfffffffeu;     // no free space left (or past the time limit)
constexpr std::uint32_t kNoPoint = 0xffffffffu;  // end of a cell's list of points

template <int D>
class Sampler {
 public:
  explicit Sampler(const SamplerParams& params)
      : params_(params),
        grid_(params),
        side_(sides(grid_)),
        radius2_(params.radius * params.radius),
        cover_limit2_(radius2_ * (1.0 - kCoverMargin)),
        mask_(side_, params.radius, cover_limit2_),
        streams_(params.seed) {
    for (int a = 0; a < D; ++a) extent_[a] = params.extent[a];
    cell_volume_ = grid_.cell_volume();
    cell_count_ = grid_.count();
    // Balls of radius R/2 around a cell's points are disjoint and lie in the cell grown by
    // R/2 on every side: that bounds the points per cell, and so the images of a gather.
    double grown = 1.0;
    for (int a = 0; a < D; ++a) grown *= side_[a] + params.radius;
    max_per_cell_ = static_cast<std::size_t>(grown / ball_volume(D, params.radius / 2)) + 1;
    images_.resize((grid_.neighbours() + 1) * max_per_cell_);
    fresh_images_.resize(images_.size());
    scratch_.resize(images_.size() * (kMaxLevel + 2));
    lattice_masks_.resize(scratch_.size());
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
    if (params_.stop != StopRule::count) return kNoLimit;
    double volume = 1;
    for (int a = 0; a < D; ++a) volume *= extent_[a];
    const double theta = static_cast<double>(params_.count) * tau_per_time_ / volume;
    const double saturated = D == 2 ? detail::kSaturation2d : detail::kSaturation3d;
    if (!(theta < 0.9 * saturated)) return kNoLimit;
    return 1.5 * theta / (1 - theta / saturated);
  }

  // Resolves every cell's proposals up to tau_limit_, reporting progress in [base, base + span].
  void sweep(const ProgressCallback& progress, double base, double span) {
    Index index{};
    const std::int64_t cells = static_cast<std::int64_t>(cell_count_);
    for (std::int64_t c = 0; c < cells; ++c) {
      if (progress && c % kCellsPerProgress == 0) {
        progress_fraction_ = base + span * static_cast<double>(c) / static_cast<double>(cells);
        report(progress);
      }
      resolve(c, index);
      grid_.advance(index);
    }
  }

  // Calls the progress callback with the fraction reached; throws when it cancels.
  void report(const ProgressCallback& progress) const {
    if (progress && !progress(progress_fraction_)) {
      throw Error(ErrorCode::cancelled, "", "sampling was cancelled");
    }
  }

  static std::array<double, D> sides(const detail::CellGrid<D>& grid) {
    std::array<double, D> side;
    for (int a = 0; a < D; ++a) side[a] = grid.side(a);
    return side;
  }

  PointSet run(SampleStats* stats, const ProgressCallback& progress) {
    // Done cells hold +inf, which must never be within the limit.
    tau_per_time_ = ball_volume(D, params_.radius / 2);
    tau_limit_ = first_limit();
    // Allocated without initialising and filled here, with progress on the way: first touching
    // the pages of a large grid takes a noticeable time (0.6 s for 9e6 cells on a small VM).
    time_.reset(new double[cell_count_]);
    state_.reset(new std::uint32_t[cell_count_]);
    head_.reset(new std::uint32_t[cell_count_]);
    progress_ = &progress;
    for (std::uint64_t c = 0; c < cell_count_; ++c) {
      if (c % kCellsPerProgress == 0) report(progress);
      SplitMix64 first = streams_.first(static_cast<std::int64_t>(c));
      time_[c] = first.exponential() / cell_volume_;
      state_[c] = kFresh;
      head_[c] = kNoPoint;
    }

    double reserve = expected_points(params_);
    // A count's sweeps stop a little past it (vectors grow if they do not).
    if (params_.stop == StopRule::count) {
      reserve = std::min(reserve, 1.25 * static_cast<double>(params_.count) + 64);
    }
    positions_.reserve(static_cast<std::size_t>(reserve) * D);
    times_.reserve(static_cast<std::size_t>(reserve));
    next_.reserve(static_cast<std::size_t>(reserve));

    // A count need not wait for saturation: sweep to a time that probably holds `count` points
    // and raise the limit when short. Resolving to a higher limit continues the same run (order
    // independence), so the earliest `count` points are those of the saturated run. Progress
    // stays monotone: each further sweep takes a quarter of what is left of the bar.
    double progress_base = 0;
    double progress_span = params_.stop == StopRule::count ? 0.75 : 1.0;
    for (;;) {
      sweep(progress, progress_base, progress_span);
      if (params_.stop != StopRule::count || times_.size() >= params_.count ||
          tau_limit_ == kNoLimit) {
        break;
      }
      tau_limit_ = tau_limit_ < kSaturateAbove ? kCountLimitGrowth * tau_limit_ : kNoLimit;
      progress_base += progress_span;
      progress_span *= 0.25;
    }
    if (progress) progress(1.0);

    PointSet out;
    out.dimension = D;
    for (int a = 0; a < D; ++a) out.extent[a] = extent_[a];
    out.radius = params_.radius;
    out.boundary = params_.boundary;
    for (double& t : times_) t *= tau_per_time_;
    out.positions = std::move(positions_);
    out.times = std::move(times_);
    if (stats) {
      stats->cells = cell_count_;
      stats->darts = darts_;
      stats->scans = scans_;
      stats->visits = visits_;
      stats->splits = splits_;
      stats->dropped_slivers = dropped_;
      stats->peak_subcells = peak_subcells_;
    }
    return out;
  }

 private:
  using Index = typename detail::CellGrid<D>::Index;
  // The 3^D lattice of children's corners: digits of each point, and each child's corners.
  using Mask = detail::BoxMask<D>;
  static constexpr int kMaskLevel = Mask::kLevel;
  static constexpr int kMaskWords = Mask::kWords;
  static constexpr std::size_t kNoTail = ~std::size_t{0};
  static constexpr int kLatticePoints = D == 2 ? 9 : 27;
  static constexpr std::array<std::array<int, D>, kLatticePoints> kLatticeDigit = [] {
    std::array<std::array<int, D>, kLatticePoints> digit{};
    for (int k = 0; k < kLatticePoints; ++k) {
      for (int a = 0, rest = k; a < D; ++a, rest /= 3) digit[k][a] = rest % 3;
    }
    return digit;
  }();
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
  // A dyadic sub-cell in unit-cell coordinates: [lo, lo + 2^-level) on every axis.
  // Corners are fixed-point multiples of 2^-kMaxLevel, so a sub-cell takes 4 * D + 4 bytes.
  struct SubCell {
    std::array<std::uint32_t, D> lo;
    std::uint32_t level;
    double corner(int a) const { return lo[a] * kFixedUnit; }
  };
  // The offset of child bit 1 at `level`, in fixed-point units.
  static std::uint32_t child_step(int level) { return std::uint32_t{1} << (kMaxLevel - level); }
  // A kept point seen from a cell: its image's coordinates in the cell's frame.
  struct Step {
    std::int64_t cell;
    Index index;
  };
  struct Image {
    std::array<double, D> x;
    std::uint32_t point;
  };
  // The cover S_c of an active cell: the boxes of its mask and the sub-cells of its tail.
  struct Cover {
    std::uint64_t mask[kMaskWords];
    std::vector<SubCell> tail;  // dyadic sub-cells finer than the boxes
    double measure = 0;         // |S_c| in cell volumes
    std::uint32_t boxes = 0;    // boxes set in the mask
    std::uint32_t seen = 0;     // points kept when the cover was last pruned
  };

  // Resolves every proposal of cell c that falls before the time limit. `path_` holds the
  // walk from c towards a local minimum; after resolving one we step back one cell, whose
  // neighbourhood changed only in that minimum's time, instead of walking again from c.
  void resolve(std::int64_t c, const Index& ic) {
    path_.clear();
    path_.push_back({c, ic});
    while (!path_.empty()) {
      const std::int64_t m = path_.back().cell;
      const Index im = path_.back().index;
      if (!within_limit(time_[m])) {
        path_.pop_back();
        continue;
      }
      std::int64_t rival;
      double rival_time;
      find_rival(m, im, rival, rival_time);
      ++scans_;
      if (earlier(m, rival, rival_time)) {
        visit(m, im, rival, rival_time);
        if (path_.size() > 1) path_.pop_back();
      } else {
        path_.push_back({rival, grid_.unflatten(rival)});
      }
    }
  }

  // The earliest neighbour of m (not m itself), ties broken by cell index. Interior cells take a
  // branchless scan of times alone; only an exact tie with m needs the index order.
  void find_rival(std::int64_t m, const Index& im, std::int64_t& rival, double& rival_time) const {
    if (grid_.interior(im)) {
      const double* time = time_.get() + m;
      double best = kInfinity;
      std::int64_t best_delta = 0;
      for (std::int64_t delta : grid_.flat_offsets()) {
        const double t = time[delta];
        const bool less = t < best;
        best = less ? t : best;
        best_delta = less ? delta : best_delta;
      }
      if (best != time_[m]) {
        rival = m + best_delta;
        rival_time = best;
        return;
      }
    }
    rival = -1;
    rival_time = kInfinity;
    grid_.for_each_neighbour(m, im, [&](std::int64_t j, const std::array<double, D>&) {
      const double t = time_[j];
      if (t < rival_time || (t == rival_time && j < rival)) {
        rival = j;
        rival_time = t;
      }
    });
  }

  // Whether a proposal at time t comes before the stop time. Compared as tau = t * v, the very
  // value returned for a kept point, so stopping at a point's returned time keeps that point.
  bool within_limit(double t) const { return t * tau_per_time_ <= tau_limit_; }

  // Whether cell m's next proposal comes before (time, index) of its rival.
  bool earlier(std::int64_t m, std::int64_t rival, double rival_time) const {
    return time_[m] < rival_time || (time_[m] == rival_time && m < rival);
  }

  // Collects the kept points of cell m and its neighbours as images in m's frame.
  std::size_t gather(std::int64_t m, const Index& im) {
    std::size_t count = 0;
    std::array<double, D> origin;
    for (int a = 0; a < D; ++a) origin[a] = static_cast<double>(im[a]) * side_[a];
    const auto add = [&](std::int64_t j, const std::array<double, D>& shift) {
      for (std::uint32_t point = head_[j]; point != kNoPoint; point = next_[point]) {
        Image& image = images_[count++];
        const double* p = &positions_[static_cast<std::size_t>(point) * D];
        for (int a = 0; a < D; ++a) image.x[a] = p[a] + shift[a] - origin[a];
        image.point = point;
      }
    };
    add(m, std::array<double, D>{});
    grid_.for_each_neighbour(m, im, add);
    return count;
  }

  bool covers_point(const std::array<double, D>& x, const Image* images, std::size_t count) const {
    for (std::size_t n = 0; n < count; ++n) {
      double d2 = 0;
      for (int a = 0; a < D; ++a) {
        const double d = x[a] - images[n].x[a];
        d2 += d * d;
      }
      if (d2 < radius2_) return true;
    }
    return false;
  }

  // True when one exclusion ball contains the whole sub-cell (farthest-corner test).
  bool covers_subcell(const SubCell& s, const Image* images, std::size_t count) const {
    const double size = kLevelSize[s.level];
    for (std::size_t n = 0; n < count; ++n) {
      double far2 = 0;
      for (int a = 0; a < D; ++a) {
        const double lo = s.corner(a) * side_[a] - images[n].x[a];
        const double hi = (s.corner(a) + size) * side_[a] - images[n].x[a];
        far2 += std::max(lo * lo, hi * hi);
      }
      if (far2 < cover_limit2_) return true;
    }
    return false;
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
  void visit(std::int64_t m, const Index& im, std::int64_t rival, double rival_time) {
    if (++visits_ % kVisitsPerProgress == 0) report(*progress_);
    std::size_t count = gather(m, im);
    SplitMix64 rng = streams_.at(m, time_[m]);
    if (state_[m] != kFresh) {
      const double pending = time_[m];
      if (!prune(m, count, rng)) return;
      if (time_[m] != pending) rng = streams_.at(m, time_[m]);  // thinned away: a new proposal
    }
    while (within_limit(time_[m]) && earlier(m, rival, rival_time)) {
      if (!propose(m, im, count, rng)) return;
      rng = streams_.at(m, time_[m]);
    }
  }

  // Moves cell m's next proposal on by Exp(rate).
  void advance_time(std::int64_t m, double rate, SplitMix64& rng) {
    assert(rate > 0 && state_[m] != kDone);
    time_[m] = detail::ProposalStreams::next_time(time_[m], rate, rng);
  }

  // Drops the sub-cells of cell m's cover that a single ball now contains (points kept since
  // the cover was last refined). The pending proposal was drawn on the old cover: it falls in
  // the dropped part with probability |dropped| / |old|, and then it is a wasted dart (exact
  // thinning). Returns whether the cell is still active.
  bool prune(std::int64_t m, std::size_t count, SplitMix64& rng) {
    const std::uint32_t slot = state_[m];
    Cover& cover = covers_[slot];
    // Only points kept since the cover was last pruned can drop more of it; point indices
    // grow in the order points are kept.
    std::size_t fresh = 0;
    for (std::size_t n = 0; n < count; ++n) {
      if (images_[n].point >= cover.seen) fresh_images_[fresh++] = images_[n];
    }
    cover.seen = static_cast<std::uint32_t>(times_.size());
    if (fresh == 0) return true;
    for (std::size_t n = 0; n < fresh; ++n) mask_.clear_ball(cover.mask, fresh_images_[n].x.data());
    std::vector<SubCell>& tail = cover.tail;
    std::size_t kept = 0;
    for (const SubCell& s : tail) {
      if (!covers_subcell(s, fresh_images_.data(), fresh)) tail[kept++] = s;
    }
    shrink_tail(tail, kept);
    const double old_measure = cover.measure;
    const double measure = update_measure(cover);
    if (measure == old_measure) return true;
    if (measure == 0) {
      release_cover(slot);
      state_[m] = kDone;
      time_[m] = kInfinity;
      return false;
    }
    thin(m, old_measure, measure, rng);
    return true;
  }

  // The pending proposal of cell m was drawn on a cover of volume old_measure that has shrunk to
  // new_measure: it lands in the removed part with probability 1 - new/old, is then wasted,
  // and the next proposal follows at rate new_measure.
  void thin(std::int64_t m, double old_measure, double new_measure, SplitMix64& rng) {
    if (new_measure < old_measure && rng.uniform() * old_measure >= new_measure) {
      ++darts_;
      advance_time(m, new_measure * cell_volume_, rng);
    }
  }

  // Resolves the next proposal of cell m; returns whether the cell is still active.
  bool propose(std::int64_t m, const Index& im, std::size_t& count, SplitMix64& rng) {
    ++darts_;
    const std::uint32_t tag = state_[m];
    // The sub-cell the dart lands in: the whole cell, a box of the mask or one of the tail.
    SubCell hit{};
    std::size_t tail_hit = kNoTail;
    if (tag != kFresh) {
      const Cover& cover = covers_[tag];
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
    for (int a = 0; a < D; ++a) local[a] = (hit.corner(a) + size * rng.uniform()) * side_[a];

    if (!covers_point(local, images_.data(), count) && keep(m, im, local, count)) {
      return refine_after_keep(m, im, count, rng);
    }

    // Wasted dart: refine the hit sub-cell and draw the next proposal on the new cover.
    std::uint32_t slot = tag;
    if (tag == kFresh) {
      slot = activate(m, count);
      // The box the dart fell in, unless one ball contains it (then the mask has dropped it).
      const std::uint32_t index = mask_.box_of(local.data());
      hit = box(index);
    }
    Cover& cover = covers_[slot];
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
      --live_subcells_;
    }
    if (refine) {
      if (hit.level < kMaxLevel) {
        split(hit, images_.data(), count, kEagerLevels, tail);
      } else {
        ++dropped_;
      }
    }
    const double measure = update_measure(cover);
    if (measure == 0) {
      release_cover(slot);
      state_[m] = kDone;
      time_[m] = kInfinity;
      return false;
    }
    advance_time(m, measure * cell_volume_, rng);
    return true;
  }

  // Gives fresh cell m its first cover: the mask of boxes that no single ball of the `count`
  // gathered points contains, and an empty tail.
  std::uint32_t activate(std::int64_t m, std::size_t count) {
    const std::uint32_t slot = acquire_cover();
    state_[m] = slot;
    Cover& cover = covers_[slot];
    for (std::uint64_t& word : cover.mask) word = Mask::kFullWord;
    for (std::size_t n = 0; n < count; ++n) mask_.clear_ball(cover.mask, images_[n].x.data());
    cover.seen = static_cast<std::uint32_t>(times_.size());
    return slot;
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
  void split(const SubCell& parent, const Image* images, std::size_t count, int budget,
             std::vector<SubCell>& cover) {
    ++splits_;
    const int level = parent.level + 1;
    const double half = kLevelSize[level];
    Image* near = scratch_.data() + static_cast<std::size_t>(level) * images_.size();
    std::size_t near_count = 0;
    for (std::size_t n = 0; n < count; ++n) {
      double near2 = 0;
      for (int a = 0; a < D; ++a) {
        const double lo = parent.corner(a) * side_[a];
        const double hi = (parent.corner(a) + 2 * half) * side_[a];
        const double d = std::max(std::max(lo - images[n].x[a], images[n].x[a] - hi), 0.0);
        near2 += d * d;
      }
      if (near2 < radius2_) near[near_count++] = images[n];
    }
    // The children's corners form a 3^D lattice with coordinates grid[a][digit]. For every
    // ball, without branches: which lattice points it covers, and which children it contains
    // (farthest corner inside).
    double grid[D][3];
    for (int a = 0; a < D; ++a) {
      for (int digit = 0; digit < 3; ++digit) {
        grid[a][digit] = (parent.corner(a) + digit * half) * side_[a];
      }
    }
    std::uint32_t covered = 0;  // bit k: lattice point k is covered
    std::uint32_t inside = 0;   // bit c: child c lies inside one ball
    std::uint32_t* ball_covers =
        lattice_masks_.data() + static_cast<std::size_t>(level) * images_.size();
    for (std::size_t n = 0; n < near_count; ++n) {
      std::uint32_t mine = 0;  // the lattice points this ball covers
      double d2[D][3];
      for (int a = 0; a < D; ++a) {
        for (int digit = 0; digit < 3; ++digit) {
          const double d = grid[a][digit] - near[n].x[a];
          d2[a][digit] = d * d;
        }
      }
      for (int k = 0; k < kLatticePoints; ++k) {
        double sum = 0;
        for (int a = 0; a < D; ++a) sum += d2[a][kLatticeDigit[k][a]];
        mine |= static_cast<std::uint32_t>(sum < radius2_) << k;
      }
      covered |= mine;
      ball_covers[n] = mine;
      for (int child = 0; child < (1 << D); ++child) {
        double far2 = 0;
        for (int a = 0; a < D; ++a) {
          const int bit = (child >> a) & 1;
          far2 += std::max(d2[a][bit], d2[a][bit + 1]);
        }
        inside |= static_cast<std::uint32_t>(far2 < cover_limit2_) << child;
      }
    }
    for (int child = 0; child < (1 << D); ++child) {
      if ((inside >> child) & 1) continue;
      const bool all_covered = (covered & kChildCorners[child]) == kChildCorners[child];
      if (all_covered && inside_two_balls(parent, child, near, ball_covers, near_count)) continue;
      // All corners covered but no single ball: probably inside several balls together.
      if (all_covered && budget > 0 && level < kMaxLevel) {
        SubCell s;
        s.level = level;
        for (int a = 0; a < D; ++a) s.lo[a] = parent.lo[a] + ((child >> a) & 1) * child_step(level);
        split(s, near, near_count, budget - 1, cover);
      } else {
        push_child(parent, child, cover);
      }
    }
    peak_subcells_ = std::max(peak_subcells_, live_subcells_);
  }

  // Whether two of the balls reaching into `parent` together contain its child: tried only for
  // pairs that between them cover all of the child's corners (a necessary condition). Children
  // like these lie along the seam where two balls' spheres cross inside the covered region;
  // without this test they would be split again and again towards the seam.
  bool inside_two_balls(const SubCell& parent, int child, const Image* near,
                        const std::uint32_t* ball_covers, std::size_t near_count) {
    const std::uint32_t corners = kChildCorners[child];
    const double half = kLevelSize[parent.level + 1];
    double lo[D], hi[D];
    for (int a = 0; a < D; ++a) {
      lo[a] = (parent.corner(a) + ((child >> a) & 1) * half) * side_[a];
      hi[a] = (parent.corner(a) + (((child >> a) & 1) + 1) * half) * side_[a];
    }
    for (std::size_t i = 0; i < near_count; ++i) {
      if ((ball_covers[i] & corners) == 0) continue;
      for (std::size_t j = i + 1; j < near_count; ++j) {
        if (((ball_covers[i] | ball_covers[j]) & corners) != corners) continue;
        if (detail::box_inside_two_balls<D>(lo, hi, near[i].x.data(), near[j].x.data(),
                                            cover_limit2_)) {
          return true;
        }
      }
    }
    return false;
  }

  void push_child(const SubCell& parent, int child, std::vector<SubCell>& cover) {
    SubCell s;
    s.level = parent.level + 1;
    for (int a = 0; a < D; ++a) {
      s.lo[a] = parent.lo[a] + ((child >> a) & 1) * child_step(s.level);
    }
    cover.push_back(s);
    ++live_subcells_;
  }

  // Keeps the proposal at `local` in cell m unless the check on the returned coordinates
  // finds a neighbour nearer than R (rounding; see the header). Returns whether it was kept.
  bool keep(std::int64_t m, const Index& im, const std::array<double, D>& local,
            std::size_t count) {
    std::array<double, 3> x{};
    for (int a = 0; a < D; ++a) {
      x[a] = static_cast<double>(im[a]) * side_[a] + local[a];
      // The last cell's far face rounds to the extent; the box is half-open.
      if (x[a] >= extent_[a]) x[a] = std::nextafter(extent_[a], 0.0);
      if (x[a] < 0) x[a] = 0;
    }
    for (std::size_t n = 0; n < count; ++n) {
      const double* p = &positions_[static_cast<std::size_t>(images_[n].point) * D];
      if (box_distance2(D, params_.extent, params_.boundary, x.data(), p) < radius2_) {
        return false;
      }
    }
    if (times_.size() >= kNoPoint - 1) {
      throw Error(ErrorCode::resource_limit, "extent", "more than 2^32 - 2 points");
    }
    const std::uint32_t point = static_cast<std::uint32_t>(times_.size());
    for (int a = 0; a < D; ++a) positions_.push_back(x[a]);
    // A cell keeps its points in time order (its list is newest first).
    assert(head_[m] == kNoPoint || times_[head_[m]] < time_[m]);
    times_.push_back(time_[m]);
    next_.push_back(head_[m]);
    head_[m] = point;
    return true;
  }

  // After cell m kept a point (the last in times_): the point joins the images, the cover
  // loses what its ball contains (a fresh cell gets its first cover), and the next proposal
  // follows at the rate of what is left. Returns whether the cell is still active.
  bool refine_after_keep(std::int64_t m, const Index& im, std::size_t& count, SplitMix64& rng) {
    const std::uint32_t point = static_cast<std::uint32_t>(times_.size() - 1);
    Image& image = images_[count++];
    for (int a = 0; a < D; ++a) {
      image.x[a] = positions_[static_cast<std::size_t>(point) * D + a] -
                   static_cast<double>(im[a]) * side_[a];
    }
    image.point = point;
    std::uint32_t slot = state_[m];
    if (slot == kFresh) {
      slot = activate(m, count);
    } else {
      mask_.clear_ball(covers_[slot].mask, image.x.data());
      std::vector<SubCell>& tail = covers_[slot].tail;
      std::size_t kept = 0;
      for (const SubCell& s : tail) {
        if (!covers_subcell(s, &image, 1)) tail[kept++] = s;
      }
      shrink_tail(tail, kept);
    }
    // Every earlier point was tested against this cover: at a visit's start (prune) or when
    // it was kept here.
    covers_[slot].seen = static_cast<std::uint32_t>(times_.size());
    const double measure = update_measure(covers_[slot]);
    if (measure == 0) {
      release_cover(slot);
      state_[m] = kDone;
      time_[m] = kInfinity;
      return false;
    }
    advance_time(m, measure * cell_volume_, rng);
    return true;
  }

  // Cuts a tail down to its first `kept` sub-cells. Splits grow tails by doubling and prunes
  // shrink them, so a tail far below its capacity gives the rest back (in 3D most of the grid
  // holds a cover at once, and the slack would otherwise be most of the memory).
  void shrink_tail(std::vector<SubCell>& tail, std::size_t kept) {
    live_subcells_ -= tail.size() - kept;
    tail.resize(kept);
    if (tail.capacity() > 2 * kept + 4) tail.shrink_to_fit();
  }

  std::uint32_t acquire_cover() {
    ++live_covers_;
    if (!free_covers_.empty()) {
      const std::uint32_t slot = free_covers_.back();
      free_covers_.pop_back();
      return slot;
    }
    covers_.emplace_back();
    return static_cast<std::uint32_t>(covers_.size() - 1);
  }

  void release_cover(std::uint32_t slot) {
    --live_covers_;
    std::vector<SubCell>& tail = covers_[slot].tail;
    live_subcells_ -= tail.size();
    // A released slot keeps a small buffer for reuse; large ones go back to the heap, or the
    // slots of a 3D run would hold several times the live sub-cells.
    if (tail.capacity() > kKeptCoverCapacity) {
      std::vector<SubCell>().swap(tail);
    } else {
      tail.clear();
    }
    free_covers_.push_back(slot);
  }

  const SamplerParams& params_;
  const detail::CellGrid<D> grid_;
  const std::array<double, D> side_;  // the grid's, for the hot paths
  const double radius2_;
  const double cover_limit2_;
  const Mask mask_;
  const detail::ProposalStreams streams_;
  std::array<double, D> extent_{};
  std::uint64_t cell_count_ = 0;
  std::size_t max_per_cell_ = 1;
  double cell_volume_ = 0;
  double tau_per_time_ = 1;  // tau = t * v
  double tau_limit_ = kInfinity;
  const ProgressCallback* progress_ = nullptr;  // run()'s, for report() during a sweep
  double progress_fraction_ = 0;                // the fraction last reported

  std::vector<Image> images_;
  std::vector<Step> path_;
  std::vector<Image> scratch_;                // per level: the balls reaching into a sub-cell
  std::vector<std::uint32_t> lattice_masks_;  // per level and near ball: lattice points covered

  // Per cell (cell_count_ entries).
  std::unique_ptr<double[]> time_;          // next proposal time, +inf when done
  std::unique_ptr<std::uint32_t[]> state_;  // kFresh, kDone or the cell's cover slot
  std::unique_ptr<std::uint32_t[]> head_;   // first of the cell's points, kNoPoint if none
  std::vector<std::uint32_t> next_;         // per point: the next point of its cell
  // Slots of cell covers, reused through free_covers_; a deque, so that growing it never copies
  // (or holds twice) the covers alive.
  std::deque<Cover> covers_;
  std::vector<Image> fresh_images_;  // prune(): the points kept since then
  std::vector<std::uint32_t> free_covers_;
  std::vector<double> positions_;
  std::vector<double> times_;

  std::uint64_t darts_ = 0;
  std::uint64_t scans_ = 0;
  std::uint64_t visits_ = 0;
  std::uint64_t splits_ = 0;
  std::uint64_t dropped_ = 0;
  std::uint64_t live_covers_ = 0;
  std::uint64_t live_subcells_ = 0;
  std::uint64_t peak_subcells_ = 0;
};

// Keeps the `count` earliest points (by time, ties by position in the list), in list order.
void keep_earliest(PointSet& set, std::uint64_t count) {
  std::vector<double> sorted = set.times;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(count - 1),
                   sorted.end());
  const double last = sorted[count - 1];
  const std::size_t below = static_cast<std::size_t>(
      std::count_if(set.times.begin(), set.times.end(), [&](double t) { return t < last; }));
  std::size_t ties_left = count - below;
  std::size_t out = 0;
  const int d = set.dimension;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const double t = set.times[i];
    if (t > last || (t == last && ties_left == 0)) continue;
    if (t == last) --ties_left;
    set.times[out] = t;
    for (int a = 0; a < d; ++a) set.positions[out * d + a] = set.positions[i * d + a];
    ++out;
  }
  set.times.resize(out);
  set.positions.resize(out * d);
  set.times.shrink_to_fit();
  set.positions.shrink_to_fit();
}

}  // namespace

PointSet sample(const SamplerParams& params, const SampleOptions& options) {
  SampleStats* const stats = options.stats;
  const ProgressCallback& progress = options.progress;
  params.validate();
  PointSet out;
  if (params.dimension == 2) {
    out = Sampler<2>(params).run(stats, progress);
  } else {
    out = Sampler<3>(params).run(stats, progress);
  }
  if (stats) stats->estimated_bytes = static_cast<std::uint64_t>(estimated_peak_bytes(params));
  if (params.stop == StopRule::count) {
    if (out.size() < params.count) {
      throw Error(ErrorCode::unsatisfiable, "count",
                  "count: saturation holds " + std::to_string(out.size()) + " points, fewer than " +
                      std::to_string(params.count));
    }
    keep_earliest(out, params.count);
  }
  return out;
}

}  // namespace pdsgen
