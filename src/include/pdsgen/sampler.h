// pdsgen's core sampler: exact, linear-time Poisson-disk (random sequential adsorption) point
// sets on periodic or bounded boxes in 2D and 3D. Standard library only; no I/O.
//
// This work is based on: Jones & Karger, "Linear-Time Poisson-Disk Patterns" (2011,
// arXiv 1107.3013), generalised to the torus and to 3D, with the free region of each cell
// represented by sub-cells and sampled by thinning (src/core/SAMPLER.md gives the exactness
// argument).
//
// Guarantees of sample(params):
// - Minimum distance: every pair of output points is at least `radius` apart (under the torus
//   metric for periodic boxes), computed in the doubles that are returned.
// - Law: the output is distributed as random sequential adsorption (naive dart throwing of a
//   Poisson process, rate 1 per unit volume per unit time, a dart kept if it is at least
//   `radius` from every kept point), stopped at saturation, at a given time or after a given
//   number of kept points. The only departure is documented in src/core/SAMPLER.md: free slivers
//   narrower than 2^-32 of a grid cell are dropped, a bounded and counted event
//   (SampleStats::dropped_slivers), which is zero in practically every run.
// - Maximal at saturation: every point of the box lies within `radius` of an output point.
// - Deterministic: the same parameters (seed included) give bit-identical output on every run
//   and every machine with IEEE-754 doubles (no libm function is involved). Each cell draws its
//   random numbers from streams keyed by the seed, the cell and the proposal time, so a run
//   stopped at tau returns exactly the points of the saturated run with time <= tau, and a
//   count-N run its N earliest points.
// - Threads: SamplerParams::threads workers sample at once and the output is the same bytes for
//   every thread count (src/core/SAMPLER.md, "Threads").
// - With a spacing map (SamplerParams::spacing) all of the above hold with the conflict rule in
//   place of the distance `radius`: no pair of output points conflicts, the law is dart throwing
//   under the rule, and at saturation every point where the density is positive conflicts with
//   an output point (src/core/SAMPLER.md, "Variable density").
// - Complexity: O(N) time and memory: 16 bytes per grid cell (about 1.4 cells per point at
//   saturation), the output itself (d + 1 doubles per point) and a 4-byte link per point, and
//   the covers of partly resolved cells (in 2D a thin front behind the sweep, in 3D much of the
//   grid, packed between visits: about 120 bytes per point in all; see README.md, Performance).
//   A job whose estimated_peak_bytes() exceeds SamplerParams::max_memory_bytes is refused
//   before anything is allocated.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <vector>

namespace pdsgen {

enum class Boundary {
  periodic,  // the box is a torus: distances use the minimum image, every output tiles
  bounded,   // a plain box: points near a face see no neighbours beyond it
};

enum class StopRule {
  saturation,  // run until the set is maximal (the default)
  time,        // stop at dimensionless time tau (darts per unit volume times v, SAMPLER.md)
  count,       // stop right after the count-th acceptance (the first `count` points in time)
};

// How the values of a SpacingMap give the radius r(x) at each point x of the box.
enum class SpacingKind {
  // Relative point density v >= 0: r(x) = radius / v(x)^(1/d), capped at SpacingMap::radius_max,
  // so v = 1 gives `radius`. Darts where v(x) = 0 are never kept: such a region stays empty.
  density,
  // Radii in box units, each > 0: r(x) is the interpolated value, capped at radius_max.
  radius,
};

// When two points x and y conflict (a dart is kept iff it conflicts with no kept point).
enum class ConflictRule {
  max,  // |x - y| < max(r(x), r(y)): no point lies within its own radius of another
  sum,  // |x - y| < (r(x) + r(y)) / 2: hard balls of diameter r (polydisperse RSA)
};

// A field sampled on a regular grid stretched over the box. Texel i of an axis has its centre at
// (i + 0.5) * extent / size; values in between are interpolated linearly per axis (bilinear in
// 2D, trilinear in 3D), across the box's faces when it is periodic (so the map tiles) and
// clamped to the edge texels when it is bounded.
struct SpacingMap {
  SpacingKind kind = SpacingKind::density;
  // Texels per axis, each >= 1; only the first `dimension` entries are used.
  std::array<std::size_t, 3> size{0, 0, 0};
  // size[0] * size[1] (* size[2]) finite values, x fastest, then y, then z.
  std::vector<float> values;
  // The largest radius anywhere, in box units; 0 means: for a density map,
  // radius / (smallest positive value)^(1/d); for a radius map, the largest value. When given
  // it must be >= radius (density) or > 0 (radius).
  double radius_max = 0.0;
};

// The most threads a job may be given (SamplerParams::threads, ThresholdParams::threads, the
// rasterizers' `threads`): any count gives the same bytes, so more than this is a mistake.
inline constexpr int kMaxThreads = 1024;

// The machine's hardware threads (std::thread::hardware_concurrency()), 1 when unknown.
int hardware_threads();

// Throws pdsgen::Error(invalid_argument, "threads") unless 1 <= threads <= kMaxThreads.
void validate_threads(int threads);

// Everything that determines a point set (and, in `threads`, how it is computed). Defaults are
// the CLI's defaults, except `threads`.
struct SamplerParams {
  // 2 or 3.
  int dimension = 2;
  // Box size per axis in box units (pixels for an image), each > 0 and finite; only the first
  // `dimension` entries are used. A periodic box needs every used extent > 2 * radius.
  std::array<double, 3> extent{512.0, 512.0, 512.0};
  // Minimum distance R between points, in box units; > 0 and finite.
  double radius = 4.0;
  Boundary boundary = Boundary::periodic;
  StopRule stop = StopRule::saturation;
  // With StopRule::time: the dimensionless time tau >= 0 (finite). tau = t * v, v the volume
  // of a ball of radius R/2, so the coverage is close to tau while tau is small.
  double time = 0.0;
  // With StopRule::count: the number of points, >= 1.
  std::uint64_t count = 0;
  std::uint64_t seed = 1;
  // Refuse jobs whose estimated_peak_bytes() exceed this many bytes (default 8 GiB).
  std::uint64_t max_memory_bytes = std::uint64_t{8} << 30;
  // Threads that sample at once, 1 to kMaxThreads (hardware_threads() for all of them). The
  // output is the same bytes for every value; a small grid uses fewer than asked for.
  int threads = 1;
  // Spacing that varies over the box (null: `radius` everywhere). With a map the law is dart
  // throwing under `conflict` with the radius r(x) of the map; `radius` still sets the unit of
  // time (tau = t * v, v the volume of a ball of radius `radius` / 2). A periodic box needs
  // every used extent > 2 * the map's largest radius.
  std::shared_ptr<const SpacingMap> spacing;
  ConflictRule conflict = ConflictRule::max;

  // Throws pdsgen::Error(ErrorCode::invalid_argument, resource_limit or unsatisfiable) naming
  // the bad field. Only arithmetic on doubles: any values, even 1e308 or a denormal radius,
  // are refused in microseconds (with a map, after a few passes over its values).
  void validate() const;
};

// The output. Points are listed by the sampler's grid cells, in cell order (x fastest, so
// roughly row by row), and within a cell in time order; the order does not depend on the number
// of threads. Sort by `times` for arrival order.
struct PointSet {
  int dimension = 2;
  std::array<double, 3> extent{0.0, 0.0, 0.0};
  double radius = 0.0;
  Boundary boundary = Boundary::periodic;
  // Interleaved coordinates, size() * dimension values, each in [0, extent[axis]).
  std::vector<double> positions;
  // Dimensionless arrival time tau of each point (same scale as SamplerParams::time).
  std::vector<double> times;
  // With a spacing map: each point's radius r(x), in the order of `times`; empty otherwise.
  std::vector<double> radii;

  std::size_t size() const { return times.size(); }
  const double* point(std::size_t i) const { return positions.data() + i * dimension; }
  // Coverage theta = N * v / V with v the volume of a ball of radius R/2 (src/core/SAMPLER.md).
  double coverage() const;
};

// Work counters, for the benchmark and for tests of the bookkeeping. Unstable: the counters
// follow the engine's structure and may change in any release.
struct SampleStats {
  std::uint64_t cells = 0;            // grid cells
  std::uint64_t darts = 0;            // proposals drawn inside the cells' sub-cell covers
  std::uint64_t scans = 0;            // neighbourhood scans for the earliest neighbour
  std::uint64_t visits = 0;           // times a cell was found locally earliest
  std::uint64_t splits = 0;           // sub-cells split into 2^d children
  std::uint64_t dropped_slivers = 0;  // finest sub-cells dropped while possibly free (SAMPLER.md)
  std::uint64_t peak_subcells = 0;    // most sub-cells held at once, all cells together
  std::uint64_t estimated_bytes = 0;  // the memory estimate checked against max_memory_bytes
  std::uint64_t threads = 0;          // threads that sampled
  std::uint64_t clashes = 0;          // visits put off because a neighbour was being visited
  std::uint64_t deferred = 0;         // cells whose walk was put off to spare another thread's
                                      // private cells (SAMPLER.md, "Threads")
  // With a map (SAMPLER.md, "Parts"); 0 without one.
  std::uint64_t parts = 0;             // the parts cells are cut into (a cell not cut is one)
  std::uint64_t finest_cut_cells = 0;  // cells cut into the most parts (8 per axis)
  std::uint64_t octant_parts = 0;      // parts that keep their points by octant
};

// Called from within sample() at least every few milliseconds of work with the fraction of the
// grid swept so far (0 to 1, not linear in time); return false to cancel, and sample() throws
// pdsgen::Error(ErrorCode::cancelled). It must not call sample().
using ProgressCallback = std::function<bool(double fraction)>;

// What sample() reports while it works, besides its result; both optional.
struct SampleOptions {
  // Filled with the work counters of the run when not null.
  SampleStats* stats = nullptr;
  // Called as described at ProgressCallback when set.
  ProgressCallback progress = nullptr;
};

// Samples a point set. Throws pdsgen::Error for invalid parameters, for a job over the memory
// budget, (ErrorCode::unsatisfiable) when a count is asked for that saturation does not reach,
// and (ErrorCode::cancelled) when `options.progress` returns false.
PointSet sample(const SamplerParams& params, const SampleOptions& options = {});

// The most heap bytes sample(params) holds at once, the returned points included: an upper
// bound from measurements (sampler_params.cpp, "Memory"; within 2x of the real peak on large
// boxes). A double, so that an absurd box gives a huge number or infinity rather than an overflow.
// Meaningful for parameters whose dimension, extents and radius pass validate().
double estimated_peak_bytes(const SamplerParams& params);

// The bytes of the PointSet that sample(params) returns, at most (its expected size with
// headroom), for callers that keep several point sets.
double estimated_result_bytes(const SamplerParams& params);

// Volume of a ball of radius r in `dimension` (2 or 3) dimensions.
double ball_volume(int dimension, double r);

// Squared distance between a and b (each `dimension` coordinates) in the given box, using the
// minimum image on every axis when periodic.
double box_distance2(int dimension, const std::array<double, 3>& extent, Boundary boundary,
                     const double* a, const double* b);

}  // namespace pdsgen
