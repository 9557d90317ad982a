// The exact linear-time Poisson-disk sampler (Jones & Karger 2011, generalised to periodic and
// bounded boxes in 2D and 3D). Public interface and guarantees: include/pdsgen/sampler.h.
//
// ## The process we reproduce
// Random sequential adsorption (RSA): darts arrive as a Poisson process of rate 1 per unit
// volume and time; a dart is kept iff it is at least R from every dart kept before it.
//
// ## How
// The box is cut into a grid of cells of side >= R (as few as that allows), so every point
// within R of a cell lies in the 3^d block of cells around it. Jones & Karger use cells of side
// <= R/sqrt(d) holding at most one point; nothing below needs that, and the larger cells mean
// 8 (2D) or 26 (3D) neighbours instead of 20 or 116, and 1.4 cells per point instead of 2.9 or
// 7.1. A cell keeps a list of its points. Cell c keeps a cover S_c: a set of dyadic sub-cells that
// contains the free part F_c of the cell (the points farther than R from every kept point). The
// cell proposes darts as a Poisson process of rate |S_c| uniform on S_c; `time_[c]` is its next
// proposal time. Until its first dart S_c is the whole cell; then a bit mask of boxes (8 per
// axis) that no single ball contains, plus a tail of finer sub-cells where darts were wasted:
// a box hit by a wasted dart leaves the mask and its children that may hold free space join the
// tail. Building the mask from the balls at once costs less than splitting the whole cell down
// to that size, which is where most of the work went.
//
// Exactness, in three steps:
// 1. Thinning. The darts of the RSA process that fall in cell c form a Poisson process of rate
//    |cell|. Restricted to S_c they form one of rate |S_c| uniform on S_c; darts outside S_c lie
//    in covered space and would be rejected anyway. S_c only ever loses boxes and sub-cells that
//    lie entirely inside one exclusion ball (tested with the sub-cell's farthest corner) or inside
//    the union of two (cover_geometry.h: the box's vertices and edge crossings decide it), each
//    test with a relative margin of 1e-12 so rounding can only keep a sub-cell, never drop a
//    free one, and covered space stays covered, so S_c contains F_c at all later times. Changing
//    S_c after a proposal depends only on the past, so by the independent-increments property the
//    next proposal can be drawn as time + Exp(|S_c|) on the new S_c. A proposal in covered space is
//    a wasted dart; the time runs on. This is Jones & Karger's replacement rule applied to the
//    cover rather than to the exact free region.
// 2. Local order. A proposal of cell m is resolved only when its time is the smallest among m
//    and every cell within R of m (`neighbours`, a symmetric relation; ties broken by cell
//    index). Every kept point that could exclude it lies in such a cell, every earlier proposal
//    of those cells has been resolved, and all their later proposals come later, so the set of
//    kept points it is tested against is exactly the RSA state at its time. Resolving in any
//    order that respects this rule gives the same result as resolving in global time order.
//    Resolving a proposal is O(1): test it against the kept points of c and its neighbours
//    (lazy: neighbours' covers are not updated when a point is kept; their next proposal is
//    tested when it comes up, which is exact by step 1).
// 3. Finding such proposals. We sweep the cells in index order and resolve each completely;
//    to resolve cell c we walk from c to the neighbour with the smallest time until we reach a
//    cell that is a local minimum, resolve its proposal, and repeat. Times strictly decrease
//    along a walk, so it ends; a walk is short because times are independent random numbers.
//
// ## The one bounded departure from exactness
// A wasted dart splits the sub-cell it hit into 2^d children and drops the children inside one
// exclusion ball or two. Free slivers where three or more balls meet may need arbitrarily fine
// children, so splitting stops at level kMaxLevel (side 2^-32 of a cell, about 2e-10 R): a finest
// sub-cell hit by a wasted dart is dropped. The free volume this can discard is at most
// 2^(-32 d) cell volumes per event, and the events are counted in SampleStats::dropped_slivers.
// A dropped sliver changes the output only if a later dart would have been kept there; the
// expected number of later darts in it is below 2^(-32 d) * tau_end * |cell| / v, under 3e-8
// per event in 2D (|cell| / v < 5.1 for cells narrower than 2R) even for tau_end = 1e11, and
// far less in 3D.
//
// Rounding: a proposal that passes the test in the cell's frame is checked once more against
// its neighbours with box_distance2() on the returned coordinates, so the minimum distance
// holds exactly for the doubles the caller gets.
#include <pdsgen/error.h>
#include <pdsgen/rng.h>
#include <pdsgen/sampler.h>

#include "cover_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <deque>
#include <limits>
#include <string>

namespace pdsgen {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Saturation coverages (DESIGN.md §3), used only to size buffers and the memory estimate.
constexpr double kSaturation2d = 0.547070;
constexpr double kSaturation3d = 0.38413;
// Sub-cells stop splitting at this level (side 2^-kMaxLevel of the cell); see the header above.
constexpr int kMaxLevel = 32;
constexpr double kFixedUnit = 0x1.0p-32;  // 2^-kMaxLevel
// Sub-cells are dropped when their farthest corner is nearer than R * sqrt(1 - kCoverMargin).
constexpr double kCoverMargin = 1e-12;
// How many levels below the hit sub-cell a wasted dart may split at once (see split()).
// Measured with callgrind and CPU time over 0 to 4: 0 needs the fewest instructions, 1 about
// 6 % more but 20 % fewer visits (the part that misses the cache on large grids); 2 or more
// cost more of both.
constexpr int kEagerLevels = 1;
// Grids of more cells are refused. Cell and point indices are 32-bit; at this size saturation
// holds about 1.5e9 points, and keep() refuses to pass 2^32 - 2.
constexpr std::uint64_t kMaxCells = std::uint64_t{1} << 31;
// The key word of a cell's first proposal: the bits of a NaN, which no proposal time has.
constexpr std::uint64_t kInitialKey = 0x7ff8dead5eed0001ULL;
// The first level of every cover: a bit mask of 2^(kMaskLevel * D) boxes (8 x 8 in 2D, 8^3 in
// 3D, side about R/8), built from every ball reaching into the cell when the cell first needs a
// cover. Finer dyadic sub-cells appear only where a wasted dart hits a box (the tail).
constexpr int kMaskLevel = 3;
// Released cover slots keep buffers up to this many sub-cells.
constexpr std::size_t kKeptCoverCapacity = 16;
// How often sample() calls its progress callback, in swept cells.
constexpr std::int64_t kCellsPerProgress = 4096;
// Per cell: next proposal time, cover state, head of the list of its points.
constexpr std::uint64_t kBytesPerCell = sizeof(double) + 2 * sizeof(std::uint32_t);
// Memory (estimated_peak_bytes): the heap peak of sample(), measured with a counting operator
// new at R = 1 over boxes from 3R to 1000R, both boundaries and every stop rule (the figures
// are scale-free: everything is sized in units of R). Per point of the saturated set, outputs
// and the grid included: 2D about 54 bytes at saturation or a count (the covers are a thin front
// behind the sweep), up to 95 when stopped at a time (cells the time limit left partly resolved
// keep their covers until the end); 3D up to 270 (the first cells' resolution leaves covers on
// most of the grid, see README.md, Performance); plus fixed pools of at most 0.1 MiB (2D) and
// 1.1 MiB (3D). The constants below leave about 25 % above those peaks;
// tests/test_memory_estimate.cpp checks the bound and that it stays within 2x of the peak on
// large boxes.
constexpr double kPeakBytesPerPoint2d = 40;        // besides the grid's kBytesPerCell per cell
constexpr double kPeakBytesPerPoint2dTimed = 128;  // StopRule::time
constexpr double kPeakBytesPerPoint3d = 320;
constexpr double kFixedPeakBytes2d = 256 << 10;
constexpr double kFixedPeakBytes3d = 2 << 20;

// Cover state of a cell; other values index the cell's cover slot.
constexpr std::uint32_t kFresh = 0xffffffffu;    // active, cover = the whole cell
constexpr std::uint32_t kDone = 0xfffffffeu;     // no free space left (or past the time limit)
constexpr std::uint32_t kNoPoint = 0xffffffffu;  // end of a cell's list of points

// Cells per axis: the most whose side is still at least R, so that every point within R of a
// cell lies in the 3^d block around it. A cell holds several points.
double cells_per_axis(int /*dimension*/, double extent, double radius) {
  return std::max(1.0, std::floor(extent / radius));
}

double saturation_coverage(int dimension) {
  return dimension == 2 ? kSaturation2d : kSaturation3d;
}

// Expected number of points at coverage theta, with headroom (a bounded box packs a little
// denser along its faces; 5 % covers it for any valid box).
double points_at_coverage(const SamplerParams& p, double theta) {
  double volume = 1.0;
  for (int a = 0; a < p.dimension; ++a) volume *= p.extent[a];
  const double mean = theta * volume / ball_volume(p.dimension, p.radius / 2);
  return p.boundary == Boundary::bounded ? 1.05 * mean + 64 : 1.01 * mean + 64;
}

// Expected number of output points, with headroom, used to reserve the output.
double expected_points(const SamplerParams& p) {
  double theta = saturation_coverage(p.dimension);
  if (p.stop == StopRule::time) theta = std::min(theta, p.time);
  return points_at_coverage(p, theta);
}

double grid_cells(const SamplerParams& p) {
  double cells = 1;
  for (int a = 0; a < p.dimension; ++a) cells *= cells_per_axis(p.dimension, p.extent[a], p.radius);
  return cells;
}

template <int D>
class Sampler {
 public:
  explicit Sampler(const SamplerParams& params) : params_(params) {
    radius2_ = params.radius * params.radius;
    cover_limit2_ = radius2_ * (1.0 - kCoverMargin);
    periodic_ = params.boundary == Boundary::periodic;
    std::uint64_t cells = 1;
    cell_volume_ = 1.0;
    for (int a = 0; a < D; ++a) {
      cells_[a] = static_cast<std::int64_t>(cells_per_axis(D, params.extent[a], params.radius));
      extent_[a] = params.extent[a];
      side_[a] = extent_[a] / static_cast<double>(cells_[a]);
      stride_[a] = static_cast<std::int64_t>(cells);
      cells *= static_cast<std::uint64_t>(cells_[a]);
      cell_volume_ *= side_[a];
      reach_[a] = static_cast<int>(std::ceil(params.radius / side_[a]));
    }
    cell_count_ = cells;
    // Balls of radius R/2 around a cell's points are disjoint and lie in the cell grown by
    // R/2 on every side: that bounds the points per cell, and so the images of a gather.
    double grown = 1.0;
    for (int a = 0; a < D; ++a) grown *= side_[a] + params.radius;
    max_per_cell_ = static_cast<std::size_t>(grown / ball_volume(D, params.radius / 2)) + 1;
    for (int a = 0; a < D; ++a) {
      // The same arithmetic as SubCell::corner() * side, so a box and its children agree.
      for (int i = 0; i <= kMaskSide; ++i) box_edge_[a][i] = (i * (1.0 / kMaskSide)) * side_[a];
    }
    build_offsets();
    build_wrap_tables();
  }

  PointSet run(SampleStats* stats, const ProgressCallback& progress) {
    // Done cells hold +inf, which must never be within the limit.
    tau_per_time_ = ball_volume(D, params_.radius / 2);
    tau_limit_ = params_.stop == StopRule::time ? params_.time : std::numeric_limits<double>::max();
    seed_key_ = mix64(params_.seed ^ 0x5851f42d4c957f2dULL);
    time_.resize(cell_count_);
    state_.assign(cell_count_, kFresh);
    head_.assign(cell_count_, kNoPoint);
    for (std::uint64_t c = 0; c < cell_count_; ++c) {
      SplitMix64 first(cell_key(static_cast<std::int64_t>(c), kInitialKey));
      time_[c] = first.exponential() / cell_volume_;
    }

    const double reserve = expected_points(params_);
    positions_.reserve(static_cast<std::size_t>(reserve) * D);
    times_.reserve(static_cast<std::size_t>(reserve));
    next_.reserve(static_cast<std::size_t>(reserve));

    Index index{};
    const std::int64_t cells = static_cast<std::int64_t>(cell_count_);
    for (std::int64_t c = 0; c < cells; ++c) {
      // A few thousand cells take well under a millisecond.
      if (progress && c % kCellsPerProgress == 0 &&
          !progress(static_cast<double>(c) / static_cast<double>(cells))) {
        throw Error(ErrorCode::cancelled, "", "sampling was cancelled");
      }
      resolve(c, index);
      advance(index);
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
  using Index = std::array<std::int64_t, D>;
  // The 3^D lattice of children's corners: digits of each point, and each child's corners.
  // The cover's mask: kMaskSide boxes per axis, bit index x + side * (y + side * z); a row of
  // kMaskSide boxes along x lies in one word.
  static constexpr int kMaskSide = 1 << kMaskLevel;
  static constexpr int kMaskRows = D == 2 ? kMaskSide : kMaskSide * kMaskSide;
  static constexpr int kMaskWords = (kMaskRows * kMaskSide + 63) / 64;
  static constexpr double kBoxesPerCell = D == 2 ? kMaskSide * kMaskSide : kMaskRows * kMaskSide;
  static constexpr std::uint64_t kFullWord =
      kMaskRows * kMaskSide >= 64 ? ~std::uint64_t{0}
                                  : (std::uint64_t{1} << (kMaskRows * kMaskSide)) - 1;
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

  void advance(Index& index) const {
    for (int a = 0; a < D; ++a) {
      if (++index[a] < cells_[a]) return;
      index[a] = 0;
    }
  }

  // Neighbour offsets: every cell offset whose box can hold a point within R of the cell.
  void build_offsets() {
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
      if (!zero && gap2 < radius2_) {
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
    images_.resize((offsets_.size() + 1) * max_per_cell_);
    fresh_images_.resize(images_.size());
    scratch_.resize(images_.size() * (kMaxLevel + 2));
    lattice_masks_.resize(scratch_.size());
  }

  bool interior(const Index& i) const {
    for (int a = 0; a < D; ++a) {
      if (i[a] < reach_[a] || i[a] >= cells_[a] - reach_[a]) return false;
    }
    return true;
  }

  // Calls visit(cell, image_shift) for every neighbour of the cell at multi-index i; the shift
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
      bool inside = true;
      for (int a = 0; a < D; ++a) {
        const std::size_t e = static_cast<std::size_t>(i[a] + k[a] + reach_[a]);
        const std::int64_t x = wrap_cell_[a][e];
        inside = inside && x >= 0;
        j += x * stride_[a];
        shift[a] = wrap_shift_[a][e];
      }
      if (inside) visit(j, shift);
    }
  }

  // Per axis, for coordinates -reach .. n + reach - 1 (offset by reach): the cell they wrap to
  // (-1 outside a bounded box) and the shift that maps that cell's points next to them.
  void build_wrap_tables() {
    for (int a = 0; a < D; ++a) {
      for (std::int64_t x = -reach_[a]; x < cells_[a] + reach_[a]; ++x) {
        const std::int64_t wraps = x < 0 ? -((-x + cells_[a] - 1) / cells_[a]) : x / cells_[a];
        const bool outside = wraps != 0 && !periodic_;
        wrap_cell_[a].push_back(outside ? -1 : x - wraps * cells_[a]);
        wrap_shift_[a].push_back(static_cast<double>(wraps) * extent_[a]);
      }
    }
  }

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
        path_.push_back({rival, unflatten(rival)});
      }
    }
  }

  // The earliest neighbour of m (not m itself), ties broken by cell index. Interior cells take a
  // branchless scan of times alone; only an exact tie with m needs the index order.
  void find_rival(std::int64_t m, const Index& im, std::int64_t& rival, double& rival_time) const {
    if (interior(im)) {
      const double* time = time_.data() + m;
      double best = kInfinity;
      std::int64_t best_delta = 0;
      for (std::int64_t delta : flat_offsets_) {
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
    for_each_neighbour(m, im, [&](std::int64_t j, const std::array<double, D>&) {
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

  Index unflatten(std::int64_t c) const {
    Index i;
    for (int a = 0; a < D; ++a) {
      i[a] = c % cells_[a];
      c /= cells_[a];
    }
    return i;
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
    for_each_neighbour(m, im, add);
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
    ++visits_;
    std::size_t count = gather(m, im);
    SplitMix64 rng = proposal_stream(m);
    if (state_[m] != kFresh) {
      const double pending = time_[m];
      if (!prune(m, count, rng)) return;
      if (time_[m] != pending) rng = proposal_stream(m);  // thinned away: a new proposal
    }
    while (within_limit(time_[m]) && earlier(m, rival, rival_time)) {
      if (!propose(m, im, count, rng)) return;
      rng = proposal_stream(m);
    }
  }

  // The key of a cell's stream for one proposal (word = the bits of its time) or for its first
  // time (word = kInitialKey, not the bits of any finite double).
  std::uint64_t cell_key(std::int64_t c, std::uint64_t word) const {
    return mix64(seed_key_ ^ mix64(static_cast<std::uint64_t>(c) + 0x632be59bd9b4e019ULL)) + word;
  }

  SplitMix64 proposal_stream(std::int64_t m) const {
    std::uint64_t bits;
    std::memcpy(&bits, &time_[m], sizeof bits);
    return SplitMix64(mix64(cell_key(m, bits)));
  }

  // Moves cell m's next proposal on by Exp(rate); strictly later, so that no two proposals of
  // a cell share a stream (an increment below the time's last bit rounds up to one ulp).
  void advance_time(std::int64_t m, double rate, SplitMix64& rng) {
    const double next = time_[m] + rng.exponential() / rate;
    time_[m] = next > time_[m] ? next : std::nextafter(time_[m], kInfinity);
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
    for (std::size_t n = 0; n < fresh; ++n) clear_ball(cover.mask, fresh_images_[n].x.data());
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
      double r = rng.uniform() * cover.measure;
      if (r < mask_measure || tail.empty()) {
        // r / box measure is uniform on [0, boxes): the box is the k-th one set.
        const std::uint64_t k = std::min(static_cast<std::uint64_t>(r * kBoxesPerCell), boxes - 1);
        hit = box(select_bit(cover.mask, k));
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
      std::uint32_t index = 0;
      for (int a = D - 1; a >= 0; --a) {
        const double scaled = local[a] / side_[a] * kMaskSide;
        const std::uint32_t i = static_cast<std::uint32_t>(
            std::min(std::max(scaled, 0.0), static_cast<double>(kMaskSide - 1)));
        index = index * kMaskSide + i;
      }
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
    for (std::uint64_t& word : cover.mask) word = kFullWord;
    for (std::size_t n = 0; n < count; ++n) clear_ball(cover.mask, images_[n].x.data());
    cover.seen = static_cast<std::uint32_t>(times_.size());
    return slot;
  }

  // Per axis, for one ball: each box's squared distance from the ball's centre to its farther
  // face, in ascending order (value), which box that is (box), and a sentinel +inf at the end.
  struct AxisOrder {
    double value[kMaskSide + 1];
    int box[kMaskSide];
  };

  // The squared farther-face distance is V-shaped along the axis (it falls towards the box
  // nearest the centre and rises beyond), so the order is a merge outwards from that box.
  void order_axis(int a, double x, AxisOrder& order) const {
    double far[kMaskSide];
    int nearest = 0;
    for (int i = 0; i < kMaskSide; ++i) {
      const double lo = box_edge_[a][i] - x;
      const double hi = box_edge_[a][i + 1] - x;
      far[i] = std::max(lo * lo, hi * hi);
      nearest = far[i] < far[nearest] ? i : nearest;
    }
    int left = nearest - 1, right = nearest + 1;
    order.value[0] = far[nearest];
    order.box[0] = nearest;
    for (int n = 1; n < kMaskSide; ++n) {
      const bool take_left = right >= kMaskSide || (left >= 0 && far[left] <= far[right]);
      const int i = take_left ? left-- : right++;
      order.value[n] = far[i];
      order.box[n] = i;
    }
    order.value[kMaskSide] = kInfinity;
  }

  // Clears from `mask` the boxes that the ball of radius R around x (cell frame) contains: a box
  // is inside when its farther faces' squared distances, summed over the axes, are below the
  // margin-reduced R^2 (its farthest corner is inside). Only rows that hold such a box are
  // visited, and a row's boxes are found by counting sorted distances, without a scan.
  void clear_ball(std::uint64_t* mask, const double* x) const {
    // A box can lie inside the ball only if its farther face on every axis is within R; that
    // face is at least a box width away when the centre lies outside the cell's slab along the
    // axis, half a width when inside. Many balls gathered from neighbours fail this at once.
    double reach2 = 0;
    for (int a = 0; a < D; ++a) {
      const double width = box_edge_[a][1];
      const double gap = std::max(std::max(-x[a], x[a] - side_[a]), 0.0);
      const double nearest_far = gap > 0 ? gap + width : 0.5 * width;
      reach2 += nearest_far * nearest_far;
    }
    if (reach2 >= cover_limit2_) return;
    if constexpr (D == 2) {
      // 64 boxes: comparing each box is cheaper than ordering the axes.
      double far[D][kMaskSide];
      for (int a = 0; a < D; ++a) {
        for (int i = 0; i < kMaskSide; ++i) {
          const double lo = box_edge_[a][i] - x[a];
          const double hi = box_edge_[a][i + 1] - x[a];
          far[a][i] = std::max(lo * lo, hi * hi);
        }
      }
      double nearest_x = far[0][0];
      for (int i = 1; i < kMaskSide; ++i) nearest_x = std::min(nearest_x, far[0][i]);
      for (int row = 0; row < kMaskSide; ++row) {
        const double limit = cover_limit2_ - far[1][row];
        if (limit <= nearest_x) continue;
        std::uint64_t bits = 0;
        for (int i = 0; i < kMaskSide; ++i) bits |= std::uint64_t{far[0][i] < limit} << i;
        mask[0] &= ~(bits << (row * kMaskSide));
      }
      return;
    }
    AxisOrder order[D];
    for (int a = 0; a < D; ++a) order_axis(a, x[a], order[a]);
    // The boxes along x whose distance is among the m smallest, for every m.
    std::uint64_t smallest[kMaskSide + 1];
    smallest[0] = 0;
    for (int m = 0; m < kMaskSide; ++m) {
      smallest[m + 1] = smallest[m] | std::uint64_t{1} << order[0].box[m];
    }
    const double* along_x = order[0].value;
    static_assert(kMaskSide == 8, "clear_ball's search is written for 8 boxes per axis");
    const double limit = cover_limit2_ - along_x[0];
    for (int k = 0; order[D - 1].value[k] + order[1].value[0] < limit; ++k) {
      const double plane = cover_limit2_ - order[D - 1].value[k];
      const int z = order[D - 1].box[k] * kMaskSide;
      for (int n = 0; order[1].value[n] < plane - along_x[0]; ++n) {
        const double row_limit = plane - order[1].value[n];
        // How many x distances are below the limit: a branch-free binary search over 8 values.
        int m = along_x[3] < row_limit ? 4 : 0;
        m += along_x[m + 1] < row_limit ? 2 : 0;
        m += along_x[m] < row_limit ? 1 : 0;
        m += along_x[m] < row_limit ? 1 : 0;
        const int first = (z + order[1].box[n]) * kMaskSide;
        mask[first / 64] &= ~(smallest[m] << (first % 64));
      }
    }
  }

  // Set bits of a word. Written out because the builtin calls libgcc without -mpopcnt.
  static int popcount(std::uint64_t x) {
    x = x - ((x >> 1) & 0x5555555555555555ULL);
    x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
    x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0fULL;
    return static_cast<int>((x * 0x0101010101010101ULL) >> 56);
  }

  // The index of the k-th set bit of the mask (k < mask_count(mask)).
  static std::uint32_t select_bit(const std::uint64_t* mask, std::uint64_t k) {
    int w = 0;
    for (;; ++w) {
      const std::uint64_t n = static_cast<std::uint64_t>(popcount(mask[w]));
      if (k < n) break;
      k -= n;
    }
    std::uint64_t word = mask[w];
    int base = 0;
    for (int width = 32; width >= 8; width /= 2) {
      const std::uint64_t low = word & ((std::uint64_t{1} << width) - 1);
      const std::uint64_t n = static_cast<std::uint64_t>(popcount(low));
      if (k >= n) {
        k -= n;
        word >>= width;
        base += width;
      } else {
        word = low;
      }
    }
    for (; k > 0; --k) word &= word - 1;
    return static_cast<std::uint32_t>(w * 64 + base + __builtin_ctzll(word));
  }

  // The box of the mask with this index (x fastest) as a sub-cell.
  static SubCell box(std::uint32_t index) {
    SubCell s;
    s.level = kMaskLevel;
    for (int a = 0; a < D; ++a) {
      s.lo[a] = (index % kMaskSide) * child_step(kMaskLevel);
      index /= kMaskSide;
    }
    return s;
  }
  static std::uint32_t box_index(const SubCell& s) {
    std::uint32_t index = 0;
    for (int a = D - 1; a >= 0; --a) index = index * kMaskSide + s.lo[a] / child_step(kMaskLevel);
    return index;
  }

  // Recounts the cover's boxes and its volume, in cell volumes, from its mask and tail.
  static double update_measure(Cover& cover) {
    int boxes = 0;
    for (const std::uint64_t word : cover.mask) boxes += popcount(word);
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
      clear_ball(covers_[slot].mask, image.x.data());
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
  std::array<std::int64_t, D> cells_{};
  std::array<std::int64_t, D> stride_{};
  std::array<double, D> side_{};
  std::array<double, D> extent_{};
  std::array<int, D> reach_{};
  std::uint64_t cell_count_ = 0;
  std::size_t max_per_cell_ = 1;
  double cell_volume_ = 0;
  double radius2_ = 0;
  double cover_limit2_ = 0;
  double tau_per_time_ = 1;  // tau = t * v
  double tau_limit_ = kInfinity;
  std::uint64_t seed_key_ = 0;
  bool periodic_ = true;

  std::vector<std::array<int, D>> offsets_;
  std::vector<std::int64_t> flat_offsets_;
  std::array<std::vector<std::int64_t>, D> wrap_cell_;
  std::array<std::vector<double>, D> wrap_shift_;
  std::vector<Image> images_;
  std::vector<Step> path_;
  std::vector<Image> scratch_;                // per level: the balls reaching into a sub-cell
  std::vector<std::uint32_t> lattice_masks_;  // per level and near ball: lattice points covered

  std::vector<double> time_;
  std::vector<std::uint32_t> state_;  // kFresh, kDone or the cell's cover slot
  std::vector<std::uint32_t> head_;   // first of the cell's points, kNoPoint if none
  std::vector<std::uint32_t> next_;   // per point: the next point of its cell
  // Slots of cell covers, reused through free_covers_; a deque, so that growing it never copies
  // (or holds twice) the covers alive.
  std::deque<Cover> covers_;
  std::array<std::array<double, kMaskSide + 1>, D> box_edge_{};  // box faces, cell frame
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

// A count that may be far beyond 64 bits, without the decimals of std::to_string(double).
std::string format_count(double count) {
  if (count < 1e15) return std::to_string(static_cast<std::uint64_t>(count));
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", count);
  return text;
}

[[noreturn]] void invalid(const std::string& field, const std::string& why) {
  throw Error(ErrorCode::invalid_argument, field, field + ": " + why);
}

}  // namespace

double estimated_peak_bytes(const SamplerParams& p) {
  // The cover peak follows the saturated set even when a time or count stops the run early.
  const double saturated = points_at_coverage(p, saturation_coverage(p.dimension));
  const double per_point = p.dimension == 3           ? kPeakBytesPerPoint3d
                           : p.stop == StopRule::time ? kPeakBytesPerPoint2dTimed
                                                      : kPeakBytesPerPoint2d;
  const double fixed = p.dimension == 3 ? kFixedPeakBytes3d : kFixedPeakBytes2d;
  return fixed + grid_cells(p) * static_cast<double>(kBytesPerCell) + saturated * per_point;
}

double estimated_result_bytes(const SamplerParams& p) {
  double points = expected_points(p);
  if (p.stop == StopRule::count) points = std::min(points, static_cast<double>(p.count));
  return points * static_cast<double>(sizeof(double)) * (p.dimension + 1);
}

std::string describe_bytes(double bytes) {
  if (!(bytes < 1e300)) return "more than 1e300 bytes";
  if (bytes < 1024) return format_count(std::max(0.0, std::floor(bytes))) + " bytes";
  const char* const units[] = {"KiB", "MiB", "GiB", "TiB", "PiB", "EiB"};
  double value = bytes / 1024;
  int unit = 0;
  while (value >= 1024 && unit < 5) {
    value /= 1024;
    ++unit;
  }
  char text[64];
  if (value >= 1024) {
    std::snprintf(text, sizeof text, "%.3g bytes", bytes);
  } else {
    std::snprintf(text, sizeof text, value < 10 ? "%.1f %s" : "%.0f %s", value, units[unit]);
  }
  return text;
}

double ball_volume(int dimension, double r) {
  return dimension == 2 ? kPi * r * r : 4.0 / 3.0 * kPi * r * r * r;
}

double box_distance2(int dimension, const std::array<double, 3>& extent, Boundary boundary,
                     const double* a, const double* b) {
  double d2 = 0;
  for (int axis = 0; axis < dimension; ++axis) {
    double d = std::fabs(a[axis] - b[axis]);
    if (boundary == Boundary::periodic) d = std::min(d, extent[axis] - d);
    d2 += d * d;
  }
  return d2;
}

double PointSet::coverage() const {
  double volume = 1.0;
  for (int a = 0; a < dimension; ++a) volume *= extent[a];
  return static_cast<double>(size()) * ball_volume(dimension, radius / 2) / volume;
}

void SamplerParams::validate() const {
  if (dimension != 2 && dimension != 3) invalid("dimension", "must be 2 or 3");
  if (!std::isfinite(radius) || radius <= 0) invalid("radius", "must be a finite number > 0");
  for (int a = 0; a < dimension; ++a) {
    const std::string field = "extent[" + std::to_string(a) + "]";
    if (!std::isfinite(extent[a]) || extent[a] <= 0) {
      invalid(field, "must be a finite number > 0");
    }
    if (boundary == Boundary::periodic && !(extent[a] > 2 * radius)) {
      invalid(field,
              "a periodic box needs every extent > 2 * radius (a ball would overlap "
              "its own image)");
    }
  }
  if (stop == StopRule::time && !(std::isfinite(time) && time >= 0)) {
    invalid("time", "must be a finite number >= 0");
  }
  if (stop == StopRule::count && count == 0) invalid("count", "must be at least 1");

  // Size checks in floating point, before any integer arithmetic can overflow: first the
  // budget (whose message gives the figures), then the grid's 32-bit indices.
  const double bytes = estimated_peak_bytes(*this);
  if (!(bytes <= static_cast<double>(max_memory_bytes))) {
    throw Error(ErrorCode::resource_limit, "max_memory_bytes",
                "max_memory_bytes: sampling needs " + std::string(bytes < 1e300 ? "about " : "") +
                    describe_bytes(bytes) + ", over the limit of " +
                    describe_bytes(static_cast<double>(max_memory_bytes)));
  }
  const double cells = grid_cells(*this);
  if (!(cells < static_cast<double>(kMaxCells))) {
    throw Error(ErrorCode::resource_limit, "extent",
                "the box is too large for this radius: about " + format_count(cells) +
                    " grid cells, at most " + std::to_string(kMaxCells) + " are supported");
  }
  // No packing of balls of radius R/2 fills more than pi/sqrt(12) (2D) or pi/sqrt(18) (3D) of
  // space; in a bounded box they may reach R/2 beyond each face.
  double room = 1;
  for (int a = 0; a < dimension; ++a) {
    room *= extent[a] + (boundary == Boundary::bounded ? radius : 0.0);
  }
  const double densest = dimension == 2 ? 0.9069 : 0.7405;
  const double most = densest * room / ball_volume(dimension, radius / 2);
  if (stop == StopRule::count && static_cast<double>(count) > most) {
    throw Error(ErrorCode::unsatisfiable, "count",
                "count: " + std::to_string(count) +
                    " points cannot fit: even the densest packing "
                    "holds at most " +
                    format_count(std::floor(most)) + " at this radius");
  }
}

PointSet sample(const SamplerParams& params, SampleStats* stats, const ProgressCallback& progress) {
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
