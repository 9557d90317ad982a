// The benchmark's adapter to thinks/tph_poisson (Bridson's algorithm in one C header, MIT), the
// usual C library for Poisson-disk points. Not part of pdsgen: built only when the
// PDSGEN_BENCH_TPH_POISSON CMake option names a directory holding thinks/tph_poisson.h that you
// fetched yourself (see bench_sampler.cpp, "Peers").
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pdsgen::bench {

struct TphResult {
  std::vector<double> positions;  // interleaved, dimension values per point
  std::size_t peak_bytes = 0;     // the most bytes tph_poisson held at once (its allocator)
};

// Samples the box [0, side)^dimension at `radius` with tph_poisson's defaults (float
// coordinates, 30 attempts per active point, a plain box: it has no periodic mode). Throws
// std::runtime_error when tph_poisson reports an error.
TphResult tph_sample(int dimension, double side, double radius, std::uint64_t seed);

}  // namespace pdsgen::bench
