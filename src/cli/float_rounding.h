// Whether a point set keeps its minimum distance once its coordinates are rounded to float (the
// default type of .ply): a sampled set has pairs within rounding of R, and a large tile's floats
// are coarse enough to bring some of them below R.
#pragma once

#include <cstddef>

#include "pdsgen/sampler.h"

namespace pdsgen::cli {

// The pairs of `points` closer than `radius` (torus distance in a periodic box) when each
// coordinate is rounded to the nearest float. O(n) for a set with minimum distance about
// `radius`: points are bucketed in cells of side at least `radius`.
std::size_t pairs_closer_as_floats(const PointSet& points, double radius);

}  // namespace pdsgen::cli
