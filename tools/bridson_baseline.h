// The comparison baseline for pdsgen_bench: Bridson's "Fast Poisson disk sampling in arbitrary
// dimensions" (SIGGRAPH 2007 sketch) on the same periodic box, written here so that the benchmark
// compares pdsgen with the usual fast approximate method under equal conditions: same torus, same
// RNG (pdsgen::Xoshiro256pp), single thread, C++17, same compiler flags.
//
// What it is and is not: Bridson's method is neither maximal nor RSA-distributed
// (src/core/SAMPLER.md); it stops at roughly 0.88 (2D) / 0.79 (3D) of the saturation count. It is
// the speed reference that thinks/tph_poisson and most libraries implement, not a correctness
// reference.
//
// Implementation choices, kept as in the common implementations so the comparison is fair:
// - k = 30 candidates per active point, uniform in the annulus [R, 2R) (by rejection from the
//   cube [-2R, 2R)^d, which gives the same law as polar sampling without trigonometry);
// - on the first accepted candidate the point is added and the active point stays active; after
//   k failures the active point is retired (swap-and-pop from a random position);
// - a flat grid of cells of side <= R/sqrt(d), each holding at most one point index; a candidate
//   is tested against the cells within R of its cell, nearest first, with minimum-image
//   distances (the wrap offset of each window row is computed once per candidate).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace pdsgen::bench {

struct BridsonParams {
  // 2 or 3.
  int dimension = 2;
  // Periodic box size per axis (first `dimension` entries used); each must hold at least
  // 2 * reach + 1 grid cells, about 3.6 R in 2D and 4.1 R in 3D (std::invalid_argument if not).
  std::array<double, 3> extent{64.0, 64.0, 64.0};
  // Minimum distance between points, > 0.
  double radius = 1.0;
  // Candidates tried per active point before it is retired (Bridson's k).
  int candidates = 30;
  std::uint64_t seed = 1;
};

struct BridsonStats {
  std::uint64_t cells = 0;              // grid cells
  std::uint64_t candidates_tested = 0;  // annulus candidates tested against the grid
};

// Returns interleaved coordinates, dimension values per point, each in [0, extent[axis]).
// Every pair of points is at least `radius` apart under the torus metric.
std::vector<double> bridson_sample(const BridsonParams& params, BridsonStats* stats = nullptr);

}  // namespace pdsgen::bench
