// Internal: a k-d tree over a periodic point set, for the neighbour searches of the Voronoi
// cells and the pair counts. Unlike a uniform grid sized for the mean density, whose one
// crowded cell every search near a cluster would scan, a tree splits wherever the points are:
// coincident copies, a tight cluster, a line and a lattice all give depth O(log n). Periodic
// images are the tree shifted by whole tiles (image_shifts); no point is copied.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

namespace pdsgen::analyze::detail {

using Vec3 = std::array<double, 3>;

// The positions wrapped into [0, extent), three values per point (unused axes 0).
inline std::vector<double> wrap_positions(int d, const Vec3& extent,
                                          const std::vector<double>& positions) {
  const std::size_t n = positions.size() / d;
  std::vector<double> pos(n * 3, 0.0);
  for (std::size_t i = 0; i < n; ++i)
    for (int a = 0; a < d; ++a) {
      double x = positions[i * d + a];
      x -= extent[a] * std::floor(x / extent[a]);
      if (!(x < extent[a])) x = 0.0;  // x == extent after rounding, or NaN
      pos[i * 3 + a] = x;
    }
  return pos;
}

// Every whole-tile shift s * extent whose images of the tile's points can lie within `reach`
// of a point of the tile: along each axis such an image is at least (|s_a| - 1) extent_a away.
inline std::vector<Vec3> image_shifts(int d, const Vec3& extent, double reach) {
  std::array<int, 3> span{0, 0, 0};
  for (int a = 0; a < d; ++a) span[a] = static_cast<int>(std::ceil(reach / extent[a])) + 1;
  std::vector<Vec3> shifts;
  for (int z = -span[2]; z <= span[2]; ++z)
    for (int y = -span[1]; y <= span[1]; ++y)
      for (int x = -span[0]; x <= span[0]; ++x) {
        const std::array<int, 3> s{x, y, z};
        double gap2 = 0;
        for (int a = 0; a < d; ++a) {
          const double g = std::max(0, std::abs(s[a]) - 1) * extent[a];
          gap2 += g * g;
        }
        if (gap2 < reach * reach) shifts.push_back({x * extent[0], y * extent[1], z * extent[2]});
      }
  return shifts;
}

class PointTree {
 public:
  struct Node {
    Vec3 lo{0, 0, 0}, hi{0, 0, 0};     // the box of the node's points
    std::uint32_t begin = 0, end = 0;  // its range of items()
    std::int32_t left = -1, right = -1;
    bool leaf() const { return left < 0; }
  };

  // `pos` (three values per point, see wrap_positions) must outlive the tree; `items` are the
  // indices of the points to hold.
  PointTree(int d, const std::vector<double>& pos, std::vector<std::uint32_t> items)
      : d_(d), pos_(pos), items_(std::move(items)) {
    nodes_.reserve(2 * items_.size() / kLeaf + 2);
    build(0, static_cast<std::uint32_t>(items_.size()));
  }

  int dimension() const { return d_; }
  const Node& node(std::int32_t k) const { return nodes_[k]; }
  std::size_t nodes() const { return nodes_.size(); }
  static constexpr std::int32_t root() { return 0; }
  const std::vector<std::uint32_t>& items() const { return items_; }
  const double* point(std::uint32_t i) const { return pos_.data() + std::size_t{i} * 3; }

  // The squared distance from p to the node's box shifted by `shift`, computed so that it never
  // exceeds the squared length of any ((q + shift) - p) with q in the node (rounding is
  // monotone), which is how the searches compute point distances.
  double box_distance2(const Node& n, const Vec3& shift, const double* p) const {
    double s = 0;
    for (int a = 0; a < d_; ++a) {
      const double lo = (n.lo[a] + shift[a]) - p[a], hi = (n.hi[a] + shift[a]) - p[a];
      const double g = lo > 0 ? lo : (hi < 0 ? -hi : 0.0);
      s += g * g;
    }
    return s;
  }

 private:
  static constexpr std::uint32_t kLeaf = 8;

  std::int32_t build(std::uint32_t begin, std::uint32_t end) {
    const auto k = static_cast<std::int32_t>(nodes_.size());
    nodes_.emplace_back();
    Node box;
    box.begin = begin;
    box.end = end;
    box.lo = {0, 0, 0};
    box.hi = {0, 0, 0};
    for (int a = 0; a < d_; ++a) {
      box.lo[a] = 1e300;
      box.hi[a] = -1e300;
    }
    for (std::uint32_t i = begin; i < end; ++i)
      for (int a = 0; a < d_; ++a) {
        box.lo[a] = std::min(box.lo[a], point(items_[i])[a]);
        box.hi[a] = std::max(box.hi[a], point(items_[i])[a]);
      }
    if (end - begin > kLeaf) {
      int axis = 0;
      for (int a = 1; a < d_; ++a)
        if (box.hi[a] - box.lo[a] > box.hi[axis] - box.lo[axis]) axis = a;
      // A median split by rank: depth log2(n / kLeaf) even when all positions coincide.
      const std::uint32_t mid = begin + (end - begin) / 2;
      std::nth_element(
          items_.begin() + begin, items_.begin() + mid, items_.begin() + end,
          [&](std::uint32_t x, std::uint32_t y) { return point(x)[axis] < point(y)[axis]; });
      box.left = build(begin, mid);
      box.right = build(mid, end);
    }
    nodes_[k] = box;
    return k;
  }

  int d_;
  const std::vector<double>& pos_;
  std::vector<std::uint32_t> items_;
  std::vector<Node> nodes_;
};

}  // namespace pdsgen::analyze::detail
