// Internal to the core: when two exclusion balls together contain a box. The sampler uses it to
// drop sub-cells that no single ball contains but a pair does (see split() in engine_refine.h).
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <initializer_list>

namespace pdsgen::detail {

// True only if the box [lo, hi] lies inside the union of the open balls of squared radii
// `limit_a2` around `a` and `limit_b2` around `b` (D coordinates each). Conservative: callers
// pass limits a little below the radii's squares, so rounding can only make it answer false.
//
// Why the candidates below suffice: the box is inside A u B iff the part of the box outside A
// lies inside B, i.e. iff the largest squared distance to b over box \ A is below the limit. A
// convex function's maximum over a compact set is reached at an extreme point of the set's
// convex hull. A point of box \ A on the sphere of A inside a face of dimension >= 2 (or inside
// the box) is the midpoint of a short chord along the sphere's tangent, which stays outside A,
// so it is not extreme; the extreme points are therefore the box's vertices outside A and the
// points where the box's edges cross A's sphere. Nothing here needs the two radii to be equal.
template <int D>
bool box_inside_two_balls(const double* lo, const double* hi, const double* a, const double* b,
                          double limit_a2, double limit_b2) {
  const double limit2 = limit_a2;
  // Per axis, the squared distances of the box's two faces from each centre; a vertex's squared
  // distance is their sum over the axes, in axis order (as a point's own sum would be).
  double face[2][D], to_a[D][2], to_b[D][2];
  for (int k = 0; k < D; ++k) {
    face[0][k] = lo[k];
    face[1][k] = hi[k];
    for (int side = 0; side < 2; ++side) {
      const double x = side ? hi[k] : lo[k];
      to_a[k][side] = (x - a[k]) * (x - a[k]);
      to_b[k][side] = (x - b[k]) * (x - b[k]);
    }
  }
  constexpr int kVertices = 1 << D;
  double vertex_a2[kVertices];
  // The vertices first: most boxes that fail have a vertex outside both balls, and the answer
  // is the same whichever candidate is checked first. All of them, without a branch per
  // vertex: which one is outside is unpredictable, and mispredicted exits cost more than the
  // few sums they save.
  bool vertex_outside = false;
  for (int vertex = 0; vertex < kVertices; ++vertex) {
    double to_a2 = 0, to_b2 = 0;
    for (int k = 0; k < D; ++k) {
      to_a2 += to_a[k][(vertex >> k) & 1];
      to_b2 += to_b[k][(vertex >> k) & 1];
    }
    vertex_a2[vertex] = to_a2;
    vertex_outside |= (to_a2 >= limit2) & !(to_b2 < limit_b2);
  }
  if (vertex_outside) return false;
  // Crossings up to this far beyond an edge (rounding) are moved onto it. Checking a point of the
  // box that is not a candidate only makes the answer more cautious, and the shift (far below
  // the margins in the limits) cannot turn a true candidate's "outside b" into "inside".
  const double slack = 1e-9 * std::sqrt(std::max(limit_a2, limit_b2));
  // The box's edges, each as the vertex it leaves upwards and its axis: v + s e_axis, s in
  // [0, hi - lo]. From a list rather than a test of the vertex's bits, which the branch
  // predictor lost.
  struct Edge {
    int vertex, axis;
  };
  static constexpr auto kEdges = [] {
    std::array<Edge, (D << (D - 1))> edges{};
    int n = 0;
    for (int vertex = 0; vertex < (1 << D); ++vertex) {
      for (int axis = 0; axis < D; ++axis) {
        if (!((vertex >> axis) & 1)) edges[n++] = {vertex, axis};
      }
    }
    return edges;
  }();
  for (const Edge& edge : kEdges) {
    const int vertex = edge.vertex, axis = edge.axis;
    const double to_a2 = vertex_a2[vertex];
    // Both ends inside the (convex) ball: the edge never meets its sphere.
    if (to_a2 < limit2 && vertex_a2[vertex | 1 << axis] < limit2) continue;
    const double length = hi[axis] - lo[axis];
    const double along = lo[axis] - a[axis];
    // |v + s e - a|^2 = limit2  <=>  s^2 + 2 s along + (to_a2 - limit2) = 0.
    const double discriminant = along * along - (to_a2 - limit2);
    if (discriminant < 0) continue;
    const double root = std::sqrt(discriminant);
    for (const double s : {-along - root, -along + root}) {
      if (s < -slack || s > length + slack) continue;
      const double at = lo[axis] + std::min(std::max(s, 0.0), length);
      double d2 = 0;
      for (int k = 0; k < D; ++k) {
        const double x = k == axis ? at : face[(vertex >> k) & 1][k];
        d2 += (x - b[k]) * (x - b[k]);
      }
      if (!(d2 < limit_b2)) return false;
    }
  }
  return true;
}

// The same for two balls of one squared radius.
template <int D>
bool box_inside_two_balls(const double* lo, const double* hi, const double* a, const double* b,
                          double limit2) {
  return box_inside_two_balls<D>(lo, hi, a, b, limit2, limit2);
}

}  // namespace pdsgen::detail
