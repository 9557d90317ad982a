// Parameter validation and the memory model of the sampler: what sample() refuses before it
// allocates anything, and the small public helpers of sampler.h (box metric, ball volume, byte
// counts for messages).
#include <pdsgen/error.h>
#include <pdsgen/sampler.h>

#include "point_distance.h"
#include "sampler_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace pdsgen {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Memory (estimated_peak_bytes): the heap peak of sample(), measured with a counting operator
// new at R = 1 over boxes from 3R to 1000R, both boundaries and every stop rule (the figures
// are scale-free: everything is sized in units of R). Per point of the saturated set, outputs
// and the grid included: 2D about 54 bytes at saturation (the covers are a thin front behind
// the sweep), up to 95 when stopped at a time or a count (cells the time limit left partly
// resolved keep their covers until the end); 3D up to 270 (the first cells' resolution leaves
// covers on most of the grid, see README.md, Performance); plus fixed pools of at most 0.1 MiB (2D)
// and 1.1 MiB (3D). The constants below leave about 25 % above those peaks;
// tests/test_memory_estimate.cpp checks the bound and that it stays within 2x of the peak on
// large boxes.
constexpr double kPeakBytesPerPoint2d = 40;        // besides the grid's kBytesPerCell per cell
constexpr double kPeakBytesPerPoint2dTimed = 128;  // StopRule::time and count
constexpr double kPeakBytesPerPoint3d = 320;
constexpr double kFixedPeakBytes2d = 256 << 10;
constexpr double kFixedPeakBytes3d = 2 << 20;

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

// Expected number of points at coverage theta, with headroom (a bounded box packs a little
// denser along its faces; 5 % covers it for any valid box).
double points_at_coverage(const SamplerParams& p, double theta) {
  double volume = 1.0;
  for (int a = 0; a < p.dimension; ++a) volume *= p.extent[a];
  const double mean = theta * volume / ball_volume(p.dimension, p.radius / 2);
  return p.boundary == Boundary::bounded ? 1.05 * mean + 64 : 1.01 * mean + 64;
}

[[noreturn]] void invalid(const std::string& field, const std::string& why) {
  throw Error(ErrorCode::invalid_argument, field, field + ": " + why);
}

}  // namespace

namespace detail {

double cells_per_axis(double extent, double radius) {
  return std::max(1.0, std::floor(extent / radius));
}

double grid_cells(const SamplerParams& p) {
  double cells = 1;
  for (int a = 0; a < p.dimension; ++a) cells *= cells_per_axis(p.extent[a], p.radius);
  return cells;
}

unsigned sampler_threads(const SamplerParams& p) {
  const auto threads = static_cast<unsigned>(std::clamp(p.threads, 1, kMaxThreads));
  // A worker's slab should be several cells thick, and a periodic axis of fewer than three cells
  // makes a cell its own neighbour.
  double slowest = cells_per_axis(p.extent[p.dimension - 1], p.radius);
  for (int a = 0; a < p.dimension; ++a) {
    if (p.boundary == Boundary::periodic && cells_per_axis(p.extent[a], p.radius) < 3) return 1;
  }
  const double thick = std::floor(slowest / kMinSlabCells);
  return static_cast<unsigned>(std::max(1.0, std::min(static_cast<double>(threads), thick)));
}

double max_points_per_cell(const SamplerParams& p) {
  double grown = 1;
  for (int a = 0; a < p.dimension; ++a) {
    grown *= p.extent[a] / cells_per_axis(p.extent[a], p.radius) + p.radius;
  }
  return std::floor(grown / ball_volume(p.dimension, p.radius / 2)) + 1;
}

double worker_bytes(const SamplerParams& p) {
  // As the engine sizes them: the images of a cell's neighbourhood (at most 3^d cells, each
  // with at most max_points_per_cell points), once per split level and twice more, with a
  // lattice mask per image and level; and one block of the point store.
  const double images = (p.dimension == 2 ? 9 : 27) * max_points_per_cell(p);
  const double image_bytes = 8.0 * p.dimension + 8;
  const double levels = kMaxLevel + 2;
  const double block_bytes = (8.0 * (p.dimension + 1) + 4) * (1 << kPointBlockBits);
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
  // The cover peak follows the saturated set even when a time or count stops the run early.
  const double saturated = points_at_coverage(p, saturation_coverage(p.dimension));
  // A count stops at a time first (sampler.cpp, first_limit), and leaves covers as a time does.
  const double per_point = p.dimension == 3                 ? kPeakBytesPerPoint3d
                           : p.stop == StopRule::saturation ? kPeakBytesPerPoint2d
                                                            : kPeakBytesPerPoint2dTimed;
  // The fixed pools hold one thread's buffers; every further thread has its own.
  const double fixed = (p.dimension == 3 ? kFixedPeakBytes3d : kFixedPeakBytes2d) +
                       (detail::sampler_threads(p) - 1) * detail::worker_bytes(p);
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

}  // namespace pdsgen
