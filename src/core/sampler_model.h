// Internal to the core: the sampler's size model, shared by the engine (sampler_engine.h) and by
// parameter validation and the memory estimate (sampler_params.cpp): how the box is cut into
// cells, how many points to expect, and what a job costs.
#pragma once

#include <pdsgen/sampler.h>

#include <cmath>
#include <cstdint>

namespace pdsgen::detail {

// Saturation coverages (src/core/SAMPLER.md, "Reference values"), used only to size buffers and
// the memory estimate.
constexpr double kSaturation2d = 0.547070;
constexpr double kSaturation3d = 0.38413;
// Grids of more cells are refused. Cell and point indices are 32-bit; at this size saturation
// holds about 1.5e9 points, and the engine refuses to keep more than 2^32 - 2.
constexpr std::uint64_t kMaxCells = std::uint64_t{1} << 31;
// Per cell: next proposal time, cover state, head of the list of its points, and with several
// threads a claim byte.
constexpr std::uint64_t kBytesPerCell = sizeof(double) + 2 * sizeof(std::uint32_t) + 1;
// Sub-cells stop splitting at this level (side 2^-kMaxLevel of the cell): the bounded departure
// of src/core/SAMPLER.md.
constexpr int kMaxLevel = 32;
// log2 of the points per block of the sampler's point store: each thread fills one block at a
// time.
constexpr int kPointBlockBits = 10;
// Each sampling thread's slab is at least this many cells thick.
constexpr double kMinSlabCells = 4;

// Scratch levels of a worker: split() recurses at most kEagerLevels (1) deep, so two levels of
// scratch are live at once, and the levels take them in turn.
constexpr int kScratchLevels = 2;

// The radii of a spacing map (p.spacing set, its values valid): the largest r anywhere
// (SpacingMap::radius_max, or its default), the smallest, and whether r is `radius` everywhere.
struct SpacingBounds {
  double r_min = 0;
  double r_max = 0;
  bool uniform = false;
};
SpacingBounds spacing_bounds(const SamplerParams& p);

// Reading the bounds scans every texel, and one public call asks for them many times (the grid,
// the threads, the memory model, the engine). Such a call (sample(), validate(), the estimates)
// holds them with this scope for its duration, on its thread, and spacing_bounds() of the same
// map, radius and dimension returns them: a map cannot change during the call that reads it.
class SpacingBoundsScope {
 public:
  explicit SpacingBoundsScope(const SamplerParams& p);
  ~SpacingBoundsScope();
  SpacingBoundsScope(const SpacingBoundsScope&) = delete;
  SpacingBoundsScope& operator=(const SpacingBoundsScope&) = delete;

  struct Held {
    const SpacingMap* map = nullptr;
    double radius = 0;
    int dimension = 0;
    SpacingBounds bounds;
  };

 private:
  Held previous_;
};

// Whether the run samples with a map (not the uniform engine): a map that gives `radius`
// everywhere samples as the uniform run does.
bool variable_spacing(const SamplerParams& p);

// The radius the grid is sized for (the largest r) and the smallest distance between two points
// (the smallest r): both `radius` for a uniform run.
double cell_radius(const SamplerParams& p);
double min_spacing(const SamplerParams& p);

// Cells per axis: the most whose side is still at least R, so that every point within R of a
// cell lies in the 3^d block around it. A cell holds several points.
double cells_per_axis(double extent, double radius);

// Cells of the whole grid, as a double so that an absurd box cannot overflow.
double grid_cells(const SamplerParams& p);

// Threads a job samples with: SamplerParams::threads, fewer on a grid too small to share.
unsigned sampler_threads(const SamplerParams& p);

// The most points one grid cell can hold: balls of radius min_spacing/2 around them are
// disjoint and lie in the cell grown by that on every side; in 2D a packing inequality bounds
// it tighter (sampler_params.cpp).
double max_points_per_cell(const SamplerParams& p);
// The most images one gather can collect: the points of a cell's neighbourhood (the cells within
// reach along each axis), bounded as one box, whose points are all at least the spacing apart,
// where that is tighter than a bound per cell (3D without a map, a 30-wide cube: 123 against
// 27 x 16 = 432). The engine sizes a worker's buffers by it.
double max_images(const SamplerParams& p);

// With a map, a cell where r is small against its side is cut into parts, 2^L equal boxes per
// axis, each a process of its own (its darts, cover, time and list of points; SAMPLER.md,
// "Parts"): the cells are sized for the largest r, and where r is small a part of about that
// side holds about one point, as a cell does where r is largest, so a visit gathers and tests
// about as many points as a uniform run's. L is the most for which the part's side stays at
// least the cell's smallest r (r_lo), up to kMaxPartLevel: 8 parts per axis (a 2D cell's parts
// are the bits of a 64-bit word, a 3D cell's plane of parts is one). Measured at radius ratios 2
// to 16: parts of side r_lo / 2 or less cost more than they save (more parts than points, each
// with a gather and a cover), and so do parts of 2 r_lo at ratio 4. In 3D, parts of the deepest
// level that would be kWidestDeepPart3d times as wide as r_lo or more are not made: such a cell
// is cut a level less and its parts keep their points by octant. Where the cut stopped at 4 parts
// per axis in 3D (before 8), a part near the smallest r at ratio 16 was 4 to 5 times as wide as
// r_lo (cells are about r_max wide) and held some 50 points, by octant; 8 per axis hold 6 to 10
// (ratio 16 at 1e5 points: 5 times the uniform run's CPU per point before, 4 times now).
constexpr int kMaxPartLevel2d = 3;
constexpr int kMaxPartLevel3d = 3;
// Parts of the deepest level at least this many times as wide as their bound of r keep their
// points by octant (the engine's init_octants): only there do those lists skip enough points to
// pay for themselves. Measured with callgrind at radius ratio 16 in 3D: 3 the best of 2.5, 3
// and 4 at 1e5 points; at 1e4 within 0.5 % of 4, where 2 costs more than none. Again so with
// the octant test's gaps taken per cell (engine_gather.h): 4 costs 13 % more at 1e5 and is
// within 1 % at 1e4, where 2 and 2.5 cost 5-6 % more: a narrower part holds too few points
// per octant for its lists to pay. (Those were measured with 4 parts per axis at most in 3D.)
constexpr double kOctantWidth = 3;
// 3D parts of the deepest level (8 per axis) at least this many times as wide as r_lo are not
// made (part_level). Measured at 1e5 points (pdsgen_bench --ratio): 8 x 8 x 8 parts of 4.1 r_lo
// (ratio 32) took 27 % less CPU than 4 x 4 x 4 parts with octant lists, of 8.3 r_lo (ratio 64)
// 12 % more.
constexpr double kWidestDeepPart3d = 6;
// The most levels, up to the cap, at which a part's side stays at least r_lo.
inline int deepest_part_level(int dimension, double side, double r_lo) {
  const int most = dimension == 2 ? kMaxPartLevel2d : kMaxPartLevel3d;
  int level = 0;
  while (level < most && side * 0x1.0p-1 >= r_lo * static_cast<double>(1 << level)) ++level;
  return level;
}
// A cell's part level: deepest_part_level(), a level less for 3D parts that would be at least
// kWidestDeepPart3d times as wide as r_lo at the deepest level (see above). A part below the cap
// is less than twice as wide as r_lo, so only parts at the cap or cut a level less for this can
// be kOctantWidth times as wide: those keep their points by octant, except 3D parts at the cap
// (more than the bits of a word; the engine's init_octants).
inline int part_level(int dimension, double side, double r_lo) {
  const int level = deepest_part_level(dimension, side, r_lo);
  if (dimension == 3 && level == kMaxPartLevel3d &&
      side * std::ldexp(1.0, -level) >= kWidestDeepPart3d * r_lo) {
    return level - 1;
  }
  return level;
}
// The largest part level any cell of the run can have: from the map's smallest r.
int max_part_level(const SamplerParams& p);
// Whether some part of the run can keep its points by octant.
bool octant_parts_possible(const SamplerParams& p);
// Heap bytes per part kept by octant: a bit per octant that holds points and, per octant, the
// head of its list and the largest r of its points (a float).
inline std::uint64_t bytes_per_octant_part(int dimension) {
  return 1 + (std::uint64_t{8} << dimension);
}
// Heap bytes per part: next proposal time, cover state, head of its list of points, its bounds
// of r (two doubles).
constexpr std::uint64_t kBytesPerPart = 8 + 4 + 4 + 16;

// Heap bytes of one sampling thread's own buffers (scratch per level, free-cover lists aside).
double worker_bytes(const SamplerParams& p);

// Expected number of output points, with headroom, used to reserve the output.
double expected_points(const SamplerParams& p);

}  // namespace pdsgen::detail
