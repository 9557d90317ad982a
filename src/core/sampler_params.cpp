// Parameter validation and the memory model of the sampler: what sample() refuses before it
// allocates anything, and the small public helpers of sampler.h (box metric, ball volume, byte
// counts for messages).
#include <pdsgen/error.h>
#include <pdsgen/sampler.h>

#include "point_distance.h"
#include "sampler_model.h"
#include "spacing_field.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

namespace pdsgen {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// Memory (estimated_peak_bytes): the heap peak of sample(), measured with a counting operator
// new at R = 1 over boxes from 3R to 1000R, both boundaries and every stop rule (the figures
// are scale-free: everything is sized in units of R). Per point of the saturated set, outputs
// and the grid included: 2D about 54 bytes at saturation (the covers are a thin front behind
// the sweep), up to 95 when stopped at a time or a count (cells the time limit left partly
// resolved keep their covers until the end); 3D up to 125 (the first cells' resolution leaves
// covers on most of the grid, packed between visits, see README.md, Performance), of which
// about 103 besides the grid, measured before tail sub-cells were packed in 4 to 7 bytes
// (about 10 less since at 1e4 to 1e6 points in pdsgen_bench; the constant was kept); plus fixed
// pools of at most 0.1 MiB (2D) and 0.12 MiB (3D). From about 7e5 points 2D point blocks come in
// groups of one 2 MiB page (Sampler::point_group): at most one group partly used, 1.4 bytes per
// point at 1e6, within the headroom. The constants below leave about 25 % above those
// peaks; tests/test_memory_estimate.cpp checks the bound and that it stays within 2x of the peak on
// large boxes.
constexpr double kPeakBytesPerPoint2d = 40;        // besides the grid's kBytesPerCell per cell
constexpr double kPeakBytesPerPoint2dTimed = 128;  // StopRule::time and count
constexpr double kPeakBytesPerPoint3d = 128;
constexpr double kFixedPeakBytes2d = 256 << 10;
constexpr double kFixedPeakBytes3d = 256 << 10;

// A count that may be far beyond 64 bits, without the decimals of std::to_string(double).
std::string format_count(double count) {
  if (count < 1e15) return std::to_string(static_cast<std::uint64_t>(count));
  char text[32];
  std::snprintf(text, sizeof text, "%.3g", count);
  return text;
}

double saturation_coverage(int dimension) {
  return dimension == 2 ? detail::kSaturation2d : detail::kSaturation3d;
}

// With a map, the points per unit volume at coverage theta, theta / ball_volume(r(x) / 2),
// integrated over the box: an upper bound of the integral from the texels. A density map's
// points go as max(w, floor), floor = (radius / radius_max)^d the cap: the interpolation of the
// texels' max(w_i, floor) bounds it from above and integrates to their mean (each texel's
// interpolation weight integrates to one texel's volume, wrapped or clamped). A radius map's
// r(x) is at least the smallest texel of the 3^d block around x's texel.
double map_units(const SamplerParams& p, double r_max) {
  const SpacingMap& m = *p.spacing;
  const int d = p.dimension;
  double texels = 1;
  for (int a = 0; a < d; ++a) texels *= static_cast<double>(m.size[a]);
  double sum = 0;  // of (radius / r)^d over the texels
  if (m.kind == SpacingKind::density) {
    const double floor = std::pow(p.radius / r_max, d);
    for (const float v : m.values) sum += std::max(static_cast<double>(v), floor);
  } else {
    const auto n = [&](int a) { return static_cast<std::int64_t>(a < d ? m.size[a] : 1); };
    for (std::int64_t z = 0; z < n(2); ++z) {
      for (std::int64_t y = 0; y < n(1); ++y) {
        for (std::int64_t x = 0; x < n(0); ++x) {
          double least = r_max;
          for (std::int64_t k = 0; k < (d == 2 ? 9 : 27); ++k) {
            const std::int64_t at[3] = {x + k % 3 - 1, y + k / 3 % 3 - 1, z + k / 9 - 1};
            std::size_t index = 0, stride = 1;
            for (int a = 0; a < d; ++a) {
              index +=
                  static_cast<std::size_t>(std::clamp(at[a], std::int64_t{0}, n(a) - 1)) * stride;
              stride *= m.size[a];
            }
            least = std::min(least, static_cast<double>(m.values[index]));
          }
          sum += std::pow(p.radius / least, d);
        }
      }
    }
  }
  return sum / texels;
}

// Expected number of points at coverage theta, with headroom (a bounded box packs a little
// denser along its faces; 5 % covers it for any valid box). With a map, also for the coverage
// of a varying radius, which the uniform value need not bound (polydisperse balls pack denser):
// 30 % more.
double points_at_coverage(const SamplerParams& p, double theta) {
  double volume = 1.0;
  for (int a = 0; a < p.dimension; ++a) volume *= p.extent[a];
  double mean = theta * volume / ball_volume(p.dimension, p.radius / 2);
  if (detail::variable_spacing(p)) {
    mean *= 1.3 * map_units(p, detail::cell_radius(p));
  }
  return p.boundary == Boundary::bounded ? 1.05 * mean + 64 : 1.01 * mean + 64;
}

[[noreturn]] void invalid(const std::string& field, const std::string& why) {
  throw Error(ErrorCode::invalid_argument, field, field + ": " + why);
}

// The map's own checks (its size against the box's limits comes with the memory estimate).
void validate_spacing(const SamplerParams& p) {
  const SpacingMap& m = *p.spacing;
  double texels = 1;
  for (int a = 0; a < p.dimension; ++a) {
    if (m.size[a] == 0) invalid("spacing", "every size of the map must be at least 1");
    texels *= static_cast<double>(m.size[a]);
  }
  if (!(texels == static_cast<double>(m.values.size()))) {
    invalid("spacing", "the map holds " + std::to_string(m.values.size()) +
                           " values, its size asks for " + format_count(texels));
  }
  const bool density = m.kind == SpacingKind::density;
  if (!density && m.kind != SpacingKind::radius) invalid("spacing", "unknown kind");
  for (const float v : m.values) {
    if (!std::isfinite(v)) invalid("spacing", "the map holds a value that is not finite");
    if (density && v < 0) invalid("spacing", "a density map holds a negative value");
    if (!density && !(v > 0)) invalid("spacing", "a radius map holds a value <= 0");
  }
  if (!std::isfinite(m.radius_max) || m.radius_max < 0) {
    invalid("radius_max", "must be a finite number >= 0 (0: the map's default)");
  }
  if (density && m.radius_max > 0 && m.radius_max < p.radius) {
    invalid("radius_max", "must be >= radius for a density map");
  }
  const double r_max = detail::spacing_bounds(p).r_max;
  if (!(r_max < 1e300)) invalid("radius_max", "the largest radius of the map is not finite");
  for (int a = 0; a < p.dimension; ++a) {
    if (p.boundary == Boundary::periodic && !(p.extent[a] > 2 * r_max)) {
      char text[64];
      std::snprintf(text, sizeof text, "%.6g", r_max);
      invalid("radius_max", std::string("a periodic box needs every extent > 2 * the largest "
                                        "radius of the map, ") +
                                text + " (a ball would overlap its own image)");
    }
  }
}

}  // namespace

namespace detail {

namespace {

// The bounds the innermost SpacingBoundsScope of this thread holds (map null: none).
thread_local SpacingBoundsScope::Held held_bounds;

SpacingBounds scan_spacing_bounds(const SamplerParams& p) {
  const SpacingMap& m = *p.spacing;
  const int d = p.dimension;
  float least = std::numeric_limits<float>::infinity(), most = 0, least_positive = least;
  for (const float v : m.values) {
    least = std::min(least, v);
    most = std::max(most, v);
    if (v > 0) least_positive = std::min(least_positive, v);
  }
  SpacingBounds b;
  if (m.kind == SpacingKind::density) {
    // No positive texel: no point anywhere, and any cap does.
    b.r_max = m.radius_max > 0 ? m.radius_max
              : most > 0       ? density_radius(d, p.radius, kInfinity, least_positive)
                               : p.radius;
    b.r_min = most > 0 ? density_radius(d, p.radius, b.r_max, most) : b.r_max;
    b.uniform = least == 1 && most == 1 && b.r_max >= p.radius;
  } else {
    b.r_max = m.radius_max > 0 ? m.radius_max : static_cast<double>(most);
    b.r_min = std::min(static_cast<double>(least), b.r_max);
    b.uniform = least == most && static_cast<double>(least) == p.radius && b.r_max >= p.radius;
  }
  return b;
}

}  // namespace

SpacingBounds spacing_bounds(const SamplerParams& p) {
  const SpacingBoundsScope::Held& held = held_bounds;
  if (held.map != nullptr && held.map == p.spacing.get() && held.radius == p.radius &&
      held.dimension == p.dimension) {
    return held.bounds;
  }
  return scan_spacing_bounds(p);
}

SpacingBoundsScope::SpacingBoundsScope(const SamplerParams& p) : previous_(held_bounds) {
  // (Inside a scope of the same map, its bounds without a second scan.)
  if (p.spacing) held_bounds = {p.spacing.get(), p.radius, p.dimension, spacing_bounds(p)};
}

SpacingBoundsScope::~SpacingBoundsScope() {
  held_bounds = previous_;
}

bool variable_spacing(const SamplerParams& p) {
  return p.spacing && !spacing_bounds(p).uniform;
}

double cell_radius(const SamplerParams& p) {
  return variable_spacing(p) ? spacing_bounds(p).r_max : p.radius;
}

double min_spacing(const SamplerParams& p) {
  return variable_spacing(p) ? spacing_bounds(p).r_min : p.radius;
}

double cells_per_axis(double extent, double radius) {
  return std::max(1.0, std::floor(extent / radius));
}

double grid_cells(const SamplerParams& p) {
  double cells = 1;
  const double r = cell_radius(p);
  for (int a = 0; a < p.dimension; ++a) cells *= cells_per_axis(p.extent[a], r);
  return cells;
}

unsigned sampler_threads(const SamplerParams& p) {
  const auto threads = static_cast<unsigned>(std::clamp(p.threads, 1, kMaxThreads));
  // A worker's slab should be several cells thick, and a periodic axis of fewer than three cells
  // makes a cell its own neighbour.
  const double r = cell_radius(p);
  double slowest = cells_per_axis(p.extent[p.dimension - 1], r);
  for (int a = 0; a < p.dimension; ++a) {
    if (p.boundary == Boundary::periodic && cells_per_axis(p.extent[a], r) < 3) return 1;
  }
  const double thick = std::floor(slowest / kMinSlabCells);
  return static_cast<unsigned>(std::max(1.0, std::min(static_cast<double>(threads), thick)));
}

namespace {
// At most how many points at mutual distances of at least `spacing` lie in a box with these
// sides: balls of radius spacing / 2 around them are disjoint and lie in the box grown by that
// on every side; in 2D a packing inequality bounds it tighter. A compact convex set of area A and
// perimeter P holds at most 2A / sqrt(3) + P / 2 + 1 points at mutual distances of at least 1
// (Folkman & Graham, "A packing inequality for compact convex subsets of the plane", 1969, after
// Oler): 4 in a cell of side R where the disjoint balls allow 6. In units of the spacing, with
// margins for a distance or a face that rounding puts a little off.
double packing_bound(int dimension, const double* sides, double spacing) {
  double grown = 1;
  for (int a = 0; a < dimension; ++a) grown *= sides[a] + spacing;
  const double by_volume = std::floor(grown / ball_volume(dimension, spacing / 2)) + 1;
  if (dimension == 3) return by_volume;
  double side[2];
  for (int a = 0; a < 2; ++a) side[a] = sides[a] * (1 + 1e-9) / (spacing * (1 - 1e-9));
  const double by_packing =
      std::floor(2 / std::sqrt(3.0) * side[0] * side[1] + (side[0] + side[1]) + 1);
  return std::min(by_volume, by_packing);
}

// The smallest spacing of two kept points: with a map the map's smallest r, less a margin for
// the rounding of r(x) (its cube root is within a few ulp, not monotone to the last bit).
double kept_spacing(const SamplerParams& p) {
  return min_spacing(p) * (variable_spacing(p) ? 1 - 1e-9 : 1.0);
}
}  // namespace

double max_points_per_cell(const SamplerParams& p) {
  const double r = cell_radius(p);
  double side[3];
  for (int a = 0; a < p.dimension; ++a) side[a] = p.extent[a] / cells_per_axis(p.extent[a], r);
  return packing_bound(p.dimension, side, kept_spacing(p));
}

double max_images(const SamplerParams& p) {
  // As CellGrid takes them: the cells' sides, and along each axis the cells within reach.
  const double r = cell_radius(p);
  double cells = 1;
  double block[3];
  bool apart = true;
  for (int a = 0; a < p.dimension; ++a) {
    const double side = p.extent[a] / cells_per_axis(p.extent[a], r);
    const double across = 2 * std::ceil(r / side) + 1;
    cells *= across;
    block[a] = across * side;
    apart = apart && p.extent[a] >= r;
  }
  const double per_cell = cells * max_points_per_cell(p);
  // The images lie in the block of those cells, and two images are as far apart as their points
  // or, images of one point across a periodic box, a multiple of an extent: at least the spacing
  // where every extent is at least r (a box narrower than r holds one cell, whose images crowd).
  if (!apart) return per_cell;
  return std::min(per_cell, packing_bound(p.dimension, block, kept_spacing(p)));
}

namespace {
// The cells' smallest side.
double cell_side_min(const SamplerParams& p) {
  const double r = cell_radius(p);
  double side = std::numeric_limits<double>::infinity();
  for (int a = 0; a < p.dimension; ++a) {
    side = std::min(side, p.extent[a] / cells_per_axis(p.extent[a], r));
  }
  return side;
}
}  // namespace

int max_part_level(const SamplerParams& p) {
  if (!variable_spacing(p)) return 0;
  // Less a margin: a cell's lower bound of r may round a little below the map's smallest r.
  return deepest_part_level(p.dimension, cell_side_min(p), min_spacing(p) * (1 - 1e-9));
}

bool octant_parts_possible(const SamplerParams& p) {
  const int level = max_part_level(p);
  if (level == 0) return false;
  // In 3D only a cell cut a level short of the cap keeps octants (part_level): one whose parts
  // at the cap would be kWidestDeepPart3d times as wide as r_lo (so twice that a level less).
  if (p.dimension == 3 && level < kMaxPartLevel3d) return false;
  const double width = p.dimension == 3 ? kWidestDeepPart3d : kOctantWidth;
  return cell_side_min(p) * std::ldexp(1.0, -level) >= width * min_spacing(p) * (1 - 1e-9);
}

double worker_bytes(const SamplerParams& p) {
  // As the engine sizes them: the images of a cell's neighbourhood (max_images), once per live
  // split level and twice more, with a lattice mask per image and level; and one block of the
  // point store. With a map an image also holds its radius.
  const bool variable = variable_spacing(p);
  const double images = max_images(p);
  const double image_bytes = 8.0 * p.dimension + (variable ? 16 : 8);
  const double levels = kScratchLevels;
  const double block_bytes =
      (8.0 * (p.dimension + (variable ? 2 : 1)) + 4) * (1 << kPointBlockBits);
  return images * (levels * (image_bytes + 4) + 2 * image_bytes) + block_bytes;
}

double expected_points(const SamplerParams& p) {
  double theta = saturation_coverage(p.dimension);
  if (p.stop == StopRule::time) theta = std::min(theta, p.time);
  return points_at_coverage(p, theta);
}

}  // namespace detail

using detail::expected_points;
using detail::grid_cells;
using detail::kBytesPerCell;
using detail::kMaxCells;

double estimated_peak_bytes(const SamplerParams& p) {
  const detail::SpacingBoundsScope bounds(p);
  // The cover peak follows the saturated set even when a time or count stops the run early.
  const double saturated = points_at_coverage(p, saturation_coverage(p.dimension));
  // A count stops at a time first (sampler.cpp, first_limit), and leaves covers as a time does.
  double per_point = p.dimension == 3                 ? kPeakBytesPerPoint3d
                     : p.stop == StopRule::saturation ? kPeakBytesPerPoint2d
                                                      : kPeakBytesPerPoint2dTimed;
  // The fixed pools hold one thread's buffers; every further thread has its own. With a map
  // the buffers grow with (largest / smallest r)^d and are counted for every thread; a point
  // holds its radius twice more (store and output) and a sub-cell its bound of r.
  const bool variable = detail::variable_spacing(p);
  if (variable) per_point = 1.5 * per_point + 16;
  const double fixed = (p.dimension == 3 ? kFixedPeakBytes3d : kFixedPeakBytes2d) +
                       (detail::sampler_threads(p) - (variable ? 0 : 1)) * detail::worker_bytes(p);
  // With a map a cell also holds its bounds of r (two doubles), the index of its first part
  // (4 bytes), its part level (1), a bit per part (a word, in 3D eight) and the largest r of its
  // points (a float), and its parts (up to 2^(d L) of them, L the run's largest part level).
  // Where parts can keep their points by octant, a cell also holds a bit per part (8 bytes) and
  // a part its index among those (4) and, if it is one, its octants' lists.
  const double parts = std::ldexp(1.0, p.dimension * detail::max_part_level(p));
  double per_cell = static_cast<double>(kBytesPerCell) +
                    (variable ? 16 + 4 + 1 + (p.dimension == 3 ? 64 : 8) + 4 +
                                    static_cast<double>(detail::kBytesPerPart) * parts
                              : 0);
  if (variable && detail::octant_parts_possible(p)) {
    per_cell += 8 + (4 + static_cast<double>(detail::bytes_per_octant_part(p.dimension))) * parts;
  }
  return fixed + grid_cells(p) * per_cell + saturated * per_point;
}

double estimated_result_bytes(const SamplerParams& p) {
  const detail::SpacingBoundsScope bounds(p);
  double points = expected_points(p);
  if (p.stop == StopRule::count) points = std::min(points, static_cast<double>(p.count));
  const int radius = p.spacing ? 1 : 0;  // PointSet::radii
  return points * static_cast<double>(sizeof(double)) * (p.dimension + 1 + radius);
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
  return detail::point_distance2(dimension, extent, boundary == Boundary::periodic, a, b);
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
  validate_threads(threads);
  if (conflict != ConflictRule::max && conflict != ConflictRule::sum) {
    invalid("conflict", "must be max or sum");
  }
  if (spacing) validate_spacing(*this);
  const detail::SpacingBoundsScope bounds(*this);  // the map's values are valid from here on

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
  // space; in a bounded box they may reach R/2 beyond each face. With a map, R is its
  // smallest radius (a bound, not the map's own limit).
  const double spacing = detail::min_spacing(*this);
  double room = 1;
  for (int a = 0; a < dimension; ++a) {
    room *= extent[a] + (boundary == Boundary::bounded ? spacing : 0.0);
  }
  const double densest = dimension == 2 ? 0.9069 : 0.7405;
  const double most = densest * room / ball_volume(dimension, spacing / 2);
  if (stop == StopRule::count && static_cast<double>(count) > most) {
    throw Error(ErrorCode::unsatisfiable, "count",
                "count: " + std::to_string(count) +
                    " points cannot fit: even the densest packing "
                    "holds at most " +
                    format_count(std::floor(most)) + " at this radius");
  }
}

}  // namespace pdsgen
