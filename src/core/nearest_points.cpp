// The k-d tree of nearest_points.h.
#include "nearest_points.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "point_distance.h"

namespace pdsgen::detail {
namespace {

constexpr std::uint32_t kLeafSize = 16;

}  // namespace

NearestPoints::NearestPoints(const PointSet& points)
    : points_(points), dim_(points.dimension), periodic_(points.boundary == Boundary::periodic) {
  // Distinct positions only, each under its lowest index (the one a tie goes to): coincident
  // copies would otherwise make a leaf that no split can shrink.
  order_.resize(points.size());
  for (std::size_t i = 0; i < order_.size(); ++i) order_[i] = i;
  const auto before = [&](std::size_t a, std::size_t b) {
    const double* pa = points_.point(a);
    const double* pb = points_.point(b);
    for (int axis = 0; axis < dim_; ++axis) {
      if (pa[axis] != pb[axis]) return pa[axis] < pb[axis];
    }
    return a < b;
  };
  const auto same = [&](std::size_t a, std::size_t b) {
    return std::equal(points_.point(a), points_.point(a) + dim_, points_.point(b));
  };
  std::sort(order_.begin(), order_.end(), before);
  order_.erase(std::unique(order_.begin(), order_.end(), same), order_.end());
  if (!order_.empty()) {
    // Leaves hold more than kLeafSize / 2 positions: fewer than n / 4 of them, n / 2 nodes.
    nodes_.reserve(order_.size() / 2 + 1);
    build(0, static_cast<std::uint32_t>(order_.size()));
    coords_.reserve(order_.size() * dim_);
    for (const std::size_t i : order_) {
      coords_.insert(coords_.end(), points_.point(i), points_.point(i) + dim_);
    }
  }
}

std::int32_t NearestPoints::build(std::uint32_t begin, std::uint32_t end) {
  Node node;
  node.begin = begin;
  node.end = end;
  node.lo.fill(std::numeric_limits<double>::infinity());
  node.hi.fill(-std::numeric_limits<double>::infinity());
  for (std::uint32_t k = begin; k < end; ++k) {
    const double* p = points_.point(order_[k]);
    for (int axis = 0; axis < dim_; ++axis) {
      node.lo[axis] = std::min(node.lo[axis], p[axis]);
      node.hi[axis] = std::max(node.hi[axis], p[axis]);
    }
  }
  const auto id = static_cast<std::int32_t>(nodes_.size());
  nodes_.push_back(node);
  if (end - begin <= kLeafSize) return id;
  int axis = 0;
  for (int a = 1; a < dim_; ++a) {
    if (node.hi[a] - node.lo[a] > node.hi[axis] - node.lo[axis]) axis = a;
  }
  // Distinct positions: a box holding more than one has a positive width on some axis.
  const std::uint32_t middle = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + middle, order_.begin() + end,
                   [&](std::size_t a, std::size_t b) {
                     return points_.point(a)[axis] < points_.point(b)[axis];
                   });
  const double split = points_.point(order_[middle])[axis];
  const std::int32_t left = build(begin, middle);
  const std::int32_t right = build(middle, end);
  nodes_[id].left = left;
  nodes_[id].right = right;
  nodes_[id].axis = axis;
  nodes_[id].split = split;
  return id;
}

double NearestPoints::distance2(const double* a, const double* b) const {
  return point_distance2(dim_, points_.extent, periodic_, a, b);
}

// A lower bound of distance2(p, q) over the positions q in the node's box (on a torus, the gap
// to the nearer end of each axis' interval, either way round).
double NearestPoints::box_distance2(const Node& node, const double* p) const {
  double sum = 0;
  for (int axis = 0; axis < dim_; ++axis) {
    const double v = p[axis], lo = node.lo[axis], hi = node.hi[axis];
    if (v >= lo && v <= hi) continue;
    double d = v < lo ? lo - v : v - hi;
    if (periodic_)
      d = std::min(d, v < lo ? v + points_.extent[axis] - hi : points_.extent[axis] - v + lo);
    sum += d * d;
  }
  return sum;
}

std::pair<std::size_t, double> NearestPoints::nearest(const double* p, std::size_t hint) const {
  std::size_t best = std::numeric_limits<std::size_t>::max();
  double best_d2 = std::numeric_limits<double>::infinity();
  if (nodes_.empty()) return {best, best_d2};
  std::uint64_t evaluations = 0;
  if (hint < points_.size()) {
    best = hint;
    best_d2 = distance2(p, points_.point(hint));
    ++evaluations;
  }
  // Depth-first, nearer child first. A box is skipped only when it is farther than the best
  // (a box at the same distance may hold a tie of lower index); the bound is relaxed by a
  // relative 1e-12 so that its rounding never skips a box holding the true answer.
  std::int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (box_distance2(node, p) * (1 - 1e-12) > best_d2) continue;
    if (node.left < 0) {
      evaluations += node.end - node.begin;
      for (std::uint32_t k = node.begin; k < node.end; ++k) {
        const double d2 = distance2(p, coords_.data() + std::size_t{k} * dim_);
        if (d2 > best_d2) continue;
        const std::size_t i = order_[k];
        if (d2 < best_d2 || (d2 == best_d2 && i < best)) {
          best_d2 = d2;
          best = i;
        }
      }
      continue;
    }
    const bool left_first = p[node.axis] < node.split;
    stack[top++] = left_first ? node.right : node.left;
    stack[top++] = left_first ? node.left : node.right;
  }
  evaluations_.fetch_add(evaluations, std::memory_order_relaxed);
  return {best, best_d2};
}

}  // namespace pdsgen::detail
