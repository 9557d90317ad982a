// Point-set rasterizers: dots, the distance to the nearest point (Worley F1) and cellular
// noise. The nearest-point search (a bucket grid, and nearest_points.h where the grid would be
// slow) works for any input (sparse, clustered, coincident, a user's file), not only for
// Poisson-disk sets whose spacing is known.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "nearest_points.h"
#include "parallel.h"
#include "pdsgen/error.h"
#include "pdsgen/mask.h"
#include "pdsgen/rng.h"
#include "point_distance.h"

namespace pdsgen {
namespace {

// The same cap as the image writers: a typo in --tile is an error, not an allocation failure.
constexpr double kMaxSide = kMaxImageSide;

// Pixel index of a coordinate in [0, extent); the clamp only guards against a caller's rounding.
int pixel_index(double value, int size) {
  const int index = static_cast<int>(std::floor(value));
  return std::clamp(index, 0, size - 1);
}

// Bucket visits and distances a grid search may take before the tree answers instead: several
// times what an evenly spread set needs (about 9 buckets and 18 points in 2D, 27 and 54 in 3D).
constexpr std::size_t kSearchBudget = 256;

// Points bucketed on a grid of about two points per bucket, in CSR form: the fast search for
// evenly spread points. A search that would take more than a fixed amount of work (a crowded
// bucket, rings of empty ones) gives up, and the k-d tree answers instead, so that the time
// stays O((pixels + points) log points) whatever the layout.
class Buckets {
 public:
  explicit Buckets(const PointSet& points) : points_(points), dim_(points.dimension) {
    const double volume = points.extent[0] * points.extent[1] * (dim_ == 3 ? points.extent[2] : 1);
    const double per_length = std::pow(
        std::max<double>(1.0, static_cast<double>(points.size()) / 2.0) / volume, 1.0 / dim_);
    std::size_t total = 1;
    for (int axis = 0; axis < 3; ++axis) {
      n_[axis] = 1;
      if (axis < dim_) {
        n_[axis] =
            static_cast<int>(std::clamp(std::floor(points.extent[axis] * per_length), 1.0, 4096.0));
      }
      side_[axis] = axis < dim_ ? points.extent[axis] / n_[axis] : 1.0;
      total *= static_cast<std::size_t>(n_[axis]);
    }
    start_.assign(total + 1, 0);
    std::vector<std::size_t> cell_of(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) {
      cell_of[i] = cell_index(points.point(i));
      ++start_[cell_of[i] + 1];
    }
    for (std::size_t c = 0; c < total; ++c) start_[c + 1] += start_[c];
    std::vector<std::size_t> fill(start_.begin(), start_.end() - 1);
    members_.resize(points.size());
    for (std::size_t i = 0; i < points.size(); ++i) members_[fill[cell_of[i]]++] = i;
  }

  // The index of the point nearest to `p` and the squared distance (SIZE_MAX and +inf when
  // there are no points), ties to the lower index; nullopt when that takes more than
  // kSearchBudget bucket visits and distances.
  std::optional<std::pair<std::size_t, double>> nearest(const double* p) const {
    std::size_t best = std::numeric_limits<std::size_t>::max();
    double best_d2 = std::numeric_limits<double>::infinity();
    if (points_.size() == 0) return std::pair{best, best_d2};
    std::size_t work = 0;
    int home[3] = {0, 0, 0};
    for (int axis = 0; axis < dim_; ++axis) {
      home[axis] = std::clamp(static_cast<int>(p[axis] / side_[axis]), 0, n_[axis] - 1);
    }
    const double min_side = *std::min_element(side_.begin(), side_.begin() + dim_);
    const int max_ring = *std::max_element(n_.begin(), n_.begin() + dim_);
    const bool periodic = points_.boundary == Boundary::periodic;
    for (int ring = 0; ring <= max_ring; ++ring) {
      // Every bucket of ring `ring` lies at least (ring - 1) bucket sides away from p.
      if (ring > 0 && best_d2 < square((ring - 1) * min_side)) break;
      const int rz = dim_ == 3 ? ring : 0;
      for (int dz = -rz; dz <= rz; ++dz) {
        for (int dy = -ring; dy <= ring; ++dy) {
          const bool face = std::abs(dz) == ring || std::abs(dy) == ring;
          // Inner rows of the ring hold only its two end buckets.
          const int step = face ? 1 : std::max(1, 2 * ring);
          for (int dx = -ring; dx <= ring; dx += step) {
            int c[3] = {home[0] + dx, home[1] + dy, home[2] + dz};
            if (!wrap(c, periodic)) continue;
            const std::size_t cell = (static_cast<std::size_t>(c[2]) * n_[1] + c[1]) * n_[0] + c[0];
            work += 1 + start_[cell + 1] - start_[cell];
            if (work > kSearchBudget) return std::nullopt;
            for (std::size_t k = start_[cell]; k < start_[cell + 1]; ++k) {
              const std::size_t i = members_[k];
              const double d2 =
                  detail::point_distance2(dim_, points_.extent, periodic, p, points_.point(i));
              if (d2 < best_d2 || (d2 == best_d2 && i < best)) {
                best_d2 = d2;
                best = i;
              }
            }
          }
        }
      }
    }
    return std::pair{best, best_d2};
  }

 private:
  static double square(double x) { return x * x; }

  std::size_t cell_index(const double* p) const {
    std::size_t c[3] = {0, 0, 0};
    for (int axis = 0; axis < dim_; ++axis) {
      c[axis] = static_cast<std::size_t>(
          std::clamp(static_cast<int>(p[axis] / side_[axis]), 0, n_[axis] - 1));
    }
    return (c[2] * n_[1] + c[1]) * n_[0] + c[0];
  }

  // Brings bucket coordinates into the grid; false when a bounded box has no such bucket. On a
  // torus a ring wider than the grid visits buckets twice, which costs time but not correctness.
  bool wrap(int* c, bool periodic) const {
    for (int axis = 0; axis < dim_; ++axis) {
      if (c[axis] >= 0 && c[axis] < n_[axis]) continue;
      if (!periodic) return false;
      c[axis] = ((c[axis] % n_[axis]) + n_[axis]) % n_[axis];
    }
    return true;
  }

  const PointSet& points_;
  int dim_;
  std::array<int, 3> n_{};
  std::array<double, 3> side_{};
  std::vector<std::size_t> start_;
  std::vector<std::size_t> members_;
};

// Calls fn(pixel index, nearest point index, squared distance) for every pixel centre, the
// image rows shared by `threads` threads (each pixel's answer depends on nothing else, so the
// image is the same for any count). The k-d tree is built the first time a grid search gives
// up, once for all threads; each thread keeps its last tree answer: neighbouring pixels mostly
// share their nearest point, so each tree search starts from it.
template <typename Fn>
void for_each_nearest(const PointSet& points, const PixelGrid& grid,
                      const ProgressCallback& progress, int threads, Fn fn) {
  validate_threads(threads);
  const Buckets buckets(points);
  std::optional<detail::NearestPoints> tree;
  std::once_flag tree_built;
  const int depth = grid.dimension == 3 ? grid.size[2] : 1;
  const std::size_t rows = static_cast<std::size_t>(depth) * grid.size[1];
  const auto width = static_cast<std::size_t>(grid.size[0]);
  detail::parallel_for(threads, rows, progress, "rasterizing was cancelled",
                       [&](std::size_t begin, std::size_t end, const detail::Steps& step) {
                         std::size_t hint = std::numeric_limits<std::size_t>::max();
                         for (std::size_t row = begin; row < end && step(); ++row) {
                           const auto y = static_cast<int>(row % grid.size[1]);
                           const auto z = static_cast<int>(row / grid.size[1]);
                           std::size_t index = row * width;
                           for (int x = 0; x < grid.size[0]; ++x, ++index) {
                             const double centre[3] = {x + 0.5, y + 0.5, z + 0.5};
                             std::optional<std::pair<std::size_t, double>> found =
                                 buckets.nearest(centre);
                             if (!found) {
                               std::call_once(tree_built, [&] { tree.emplace(points); });
                               found = tree->nearest(centre, hint);
                               hint = found->first;
                             }
                             fn(index, found->first, found->second);
                           }
                         }
                       });
}

// A stable value per point from its coordinates' bits: reordering the points changes nothing.
float point_value(const double* p, int dimension, std::uint64_t seed) {
  std::uint64_t key = 0x6a09e667f3bcc909ULL;
  for (int axis = 0; axis < dimension; ++axis) {
    std::uint64_t bits = 0;
    const double value = p[axis] == 0.0 ? 0.0 : p[axis];  // -0.0 and 0.0 are one position
    std::memcpy(&bits, &value, sizeof bits);
    key = mix64(key ^ bits) + 0x9e3779b97f4a7c15ULL * (axis + 1);
  }
  // 24 bits: exactly representable as a float in [0, 1).
  return static_cast<float>(derive_seed(seed, key) >> 40) * 0x1.0p-24f;
}

// Sets the pixels of the points that lie in image rows [begin, end) (a row: y + z * height) to
// 1; false when `step` says stop.
bool set_dots(const PointSet& points, const PixelGrid& grid, std::size_t begin, std::size_t end,
              float* out, const detail::Steps& step) {
  constexpr std::size_t kPointsPerPoll = 1 << 16;
  const auto width = static_cast<std::size_t>(grid.size[0]);
  const auto height = static_cast<std::size_t>(grid.size[1]);
  const int dimension = points.dimension;
  const double* p = points.positions.data();
  for (std::size_t i = 0, n = points.size(); i < n; i += kPointsPerPoll) {
    if (i > 0 && !step.poll()) return false;
    for (const double* last = p + std::min(n - i, kPointsPerPoll) * dimension; p < last;
         p += dimension) {
      const std::size_t z = dimension == 3 ? pixel_index(p[2], grid.size[2]) : 0;
      const std::size_t row = z * height + pixel_index(p[1], grid.size[1]);
      if (row - begin < end - begin) out[row * width + pixel_index(p[0], grid.size[0])] = 1.0f;
    }
  }
  return true;
}

}  // namespace

PixelGrid pixel_grid(const PointSet& points) {
  PixelGrid grid;
  grid.dimension = points.dimension;
  for (int axis = 0; axis < points.dimension; ++axis) {
    const double extent = points.extent[axis];
    if (!(extent == std::floor(extent) && extent >= 1 && extent <= kMaxSide)) {
      throw Error(ErrorCode::invalid_argument, "extent",
                  "extent: images need whole-number extents from 1 to 65536, got extent " +
                      std::to_string(extent));
    }
    grid.size[axis] = static_cast<int>(extent);
  }
  return grid;
}

std::vector<float> rasterize_dots(const PointSet& points, const ProgressCallback& progress,
                                  int threads) {
  validate_threads(threads);
  const PixelGrid grid = pixel_grid(points);
  std::vector<float> values(grid.pixels(), 0.0f);
  const std::size_t rows = static_cast<std::size_t>(grid.dimension == 3 ? grid.size[2] : 1) *
                           static_cast<std::size_t>(grid.size[1]);
  // The image rows shared by the threads: each scans every point and sets the dots in its own
  // rows (the scan is sequential and cheap beside the scattered writes it splits), so the image
  // is the same for any count.
  detail::parallel_for(threads, rows, progress, "rasterizing was cancelled",
                       [&](std::size_t begin, std::size_t end, const detail::Steps& step) {
                         if (!set_dots(points, grid, begin, end, values.data(), step)) return;
                         for (std::size_t row = begin; row < end && step();) ++row;
                       });
  return values;
}

std::vector<float> rasterize_distance(const PointSet& points, const ProgressCallback& progress,
                                      int threads) {
  const PixelGrid grid = pixel_grid(points);
  std::vector<float> values(grid.pixels());
  for_each_nearest(points, grid, progress, threads, [&](std::size_t pixel, std::size_t, double d2) {
    values[pixel] = static_cast<float>(std::sqrt(d2));
  });
  return values;
}

std::vector<float> rasterize_cells(const PointSet& points, std::uint64_t seed,
                                   const ProgressCallback& progress, int threads) {
  const PixelGrid grid = pixel_grid(points);
  std::vector<float> per_point(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    per_point[i] = point_value(points.point(i), points.dimension, seed);
  }
  std::vector<float> values(grid.pixels(), 0.0f);
  for_each_nearest(points, grid, progress, threads,
                   [&](std::size_t pixel, std::size_t nearest, double) {
                     if (nearest < per_point.size()) values[pixel] = per_point[nearest];
                   });
  return values;
}

}  // namespace pdsgen
