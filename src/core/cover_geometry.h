// Internal to the core: when two exclusion balls together contain a box. The sampler uses it to
// drop sub-cells that no single ball contains but a pair does (see split() in sampler.cpp).
#pragma once

#include <algorithm>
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
  const auto inside_b = [&](const double* x) {
    double d2 = 0;
    for (int k = 0; k < D; ++k) d2 += (x[k] - b[k]) * (x[k] - b[k]);
    return d2 < limit_b2;
  };
  // Crossings up to this far beyond an edge (rounding) are moved onto it. Checking a point of the
  // box that is not a candidate only makes the answer more cautious, and the shift (far below
  // the margins in the limits) cannot turn a true candidate's "outside b" into "inside".
  const double slack = 1e-9 * std::sqrt(std::max(limit_a2, limit_b2));
  for (int vertex = 0; vertex < (1 << D); ++vertex) {
    double v[D];
    double to_a2 = 0;
    for (int k = 0; k < D; ++k) {
      v[k] = (vertex >> k) & 1 ? hi[k] : lo[k];
      to_a2 += (v[k] - a[k]) * (v[k] - a[k]);
    }
    if (to_a2 >= limit2 && !inside_b(v)) return false;
    // The edges leaving this vertex upwards: v + s e_axis, s in [0, hi - lo].
    for (int axis = 0; axis < D; ++axis) {
      if ((vertex >> axis) & 1) continue;
      const double length = hi[axis] - lo[axis];
      const double along = v[axis] - a[axis];
      // |v + s e - a|^2 = limit2  <=>  s^2 + 2 s along + (to_a2 - limit2) = 0.
      const double discriminant = along * along - (to_a2 - limit2);
      if (discriminant < 0) continue;
      const double root = std::sqrt(discriminant);
      for (const double s : {-along - root, -along + root}) {
        if (s < -slack || s > length + slack) continue;
        double x[D];
        for (int k = 0; k < D; ++k) x[k] = v[k];
        x[axis] = v[axis] + std::fmin(std::fmax(s, 0.0), length);
        if (!inside_b(x)) return false;
      }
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
