// The nearest point of a point set to any query position, for the distance and cells
// rasterizers: a k-d tree over the distinct positions (median splits, small leaves), searched
// with a torus-aware bound on each node's box. Unlike a uniform grid, whose crowded bucket every
// query would scan, a query visits about log(n) nodes whatever the layout: coincident copies of
// one point (kept once, under its lowest index), a tight cluster, a line, a lattice.
// Internal to the core (tests include it); no I/O.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "pdsgen/sampler.h"

namespace pdsgen::detail {

class NearestPoints {
 public:
  // Builds the tree in O(n log n); `points` must outlive this object.
  explicit NearestPoints(const PointSet& points);

  // The index of the point nearest to `p` and the squared distance (torus distance in a
  // periodic box); ties go to the lower index; SIZE_MAX and +inf for an empty set. `hint` is
  // any point index (the previous pixel's answer, say): a close one makes the search shorter.
  std::pair<std::size_t, double> nearest(const double* p, std::size_t hint) const;

  // Distances evaluated by nearest() so far: the work, for tests of the time bound. nearest()
  // may be called from several threads at once.
  std::uint64_t evaluations() const { return evaluations_.load(std::memory_order_relaxed); }

 private:
  struct Node {
    std::array<double, 3> lo, hi;  // the box of the node's positions
    std::uint32_t begin, end;      // its range of order_
    std::int32_t left = -1, right = -1;
    int axis = 0;      // inner nodes: the split axis, and the first coordinate of the right
    double split = 0;  // child on it (the query's side of it is searched first)
  };
  std::int32_t build(std::uint32_t begin, std::uint32_t end);
  double box_distance2(const Node& node, const double* p) const;
  double distance2(const double* a, const double* b) const;

  const PointSet& points_;
  int dim_;
  bool periodic_;
  std::vector<std::size_t> order_;  // distinct positions, lowest index of each, in tree order
  std::vector<double> coords_;      // their coordinates, in the same order (scanned by leaves)
  std::vector<Node> nodes_;
  mutable std::atomic<std::uint64_t> evaluations_{0};
};

}  // namespace pdsgen::detail
