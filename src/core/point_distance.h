// The squared distance between two points of a box, torus or plain: the one copy of this kernel,
// inline for the rasterizers' searches; pdsgen::box_distance2() is the public form of it.
// Internal to the core.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>

namespace pdsgen::detail {

inline double point_distance2(int dimension, const std::array<double, 3>& extent, bool periodic,
                              const double* a, const double* b) {
  double d2 = 0;
  for (int axis = 0; axis < dimension; ++axis) {
    double d = std::fabs(a[axis] - b[axis]);
    if (periodic) d = std::min(d, extent[axis] - d);
    d2 += d * d;
  }
  return d2;
}

}  // namespace pdsgen::detail
