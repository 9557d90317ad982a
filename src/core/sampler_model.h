// Internal to the core: the sampler's size model, shared by the engine (sampler_engine.h) and by
// parameter validation and the memory estimate (sampler_params.cpp): how the box is cut into
// cells, how many points to expect, and what a job costs.
#pragma once

#include <pdsgen/sampler.h>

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

// With a map, the engine keeps each cell's points in bins, this many per axis (the cell cut into
// equal boxes), so that a visit walks only the bins near enough to the cell for their largest r:
// the cells are sized for the largest r, and where r is small they hold many points that no
// point of a neighbouring cell can conflict with. Bins pay once the finest cells hold several
// points per bin (measured in 2D and 3D at radius ratios 2 to 16: none at 4, 2 per axis from 8,
// 4 in 2D at 16, where 3D gains nothing over 2); one bin without a map.
inline int point_bins_per_axis(const SamplerParams& p) {
  if (!variable_spacing(p)) return 1;
  const double ratio = cell_radius(p) / min_spacing(p);
  if (ratio < 6) return 1;
  return p.dimension == 2 && ratio >= 12 ? 4 : 2;
}
// Heap bytes per cell that the bins add to the grid's kBytesPerCell: a head and a bound of r
// (a float) per bin, less the one head counted there, and a bit per bin.
inline double point_bin_bytes(const SamplerParams& p) {
  double bins = 1;
  for (int a = 0; a < p.dimension; ++a) bins *= point_bins_per_axis(p);
  return bins == 1 ? 0 : 8 * bins - 4 + (p.dimension == 2 ? 2 : 8);
}

// Heap bytes of one sampling thread's own buffers (scratch per level, free-cover lists aside).
double worker_bytes(const SamplerParams& p);

// Expected number of output points, with headroom, used to reserve the output.
double expected_points(const SamplerParams& p);

}  // namespace pdsgen::detail
