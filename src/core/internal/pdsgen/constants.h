// Internal, not installed: the numbers several parts of the project share, defined once.
#pragma once

namespace pdsgen {

inline constexpr double kPi = 3.14159265358979323846;

// Saturation coverages of random sequential adsorption (src/core/SAMPLER.md, "Reference
// values"): the sampler sizes buffers with them, pdsanalyze reports coverage against them.
inline constexpr double kSaturationCoverage2d = 0.547070;
inline constexpr double kSaturationCoverage3d = 0.38413;

}  // namespace pdsgen
