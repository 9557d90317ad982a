// pdsgen's rasterizers: in-memory images made from point sets (dots, distance to the nearest
// point, cellular noise) and full-rank dither (threshold) masks. Standard library only; no I/O.
//
// Images have one pixel per unit of the box: pixel (x, y[, z]) covers [x, x+1) x [y, y+1)
// [x [z, z+1)] and is sampled at its centre. Values are stored x fastest, then y, then z.
// Every function here is deterministic: the same arguments give bit-identical output.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "pdsgen/sampler.h"

namespace pdsgen {

// The pixel grid of a box: width x height x depth pixels (depth 1 in 2D).
struct PixelGrid {
  int dimension = 2;
  std::array<int, 3> size{1, 1, 1};

  std::size_t pixels() const {
    return static_cast<std::size_t>(size[0]) * size[1] * (dimension == 3 ? size[2] : 1);
  }
};

// The most pixels per axis of any image or mask of this library.
inline constexpr int kMaxImageSide = 65536;

// The grid of a point set's box. Throws pdsgen::Error(invalid_argument, "extent") unless every
// extent is a whole number from 1 to kMaxImageSide.
PixelGrid pixel_grid(const PointSet& points);

// 1 at the pixel holding each point, 0 elsewhere: O(pixels + points) memory writes. `progress`
// and `threads` as for rasterize_distance (the image is bit-identical for every count); the
// threads share the scattered writes, not the zeroing of the image.
std::vector<float> rasterize_dots(const PointSet& points, const ProgressCallback& progress = {},
                                  int threads = 1);

// Each pixel centre's distance to the nearest point, in pixels (box units): the torus distance
// when the box is periodic, so the image tiles (Worley F1). An empty set gives +infinity.
// O((pixels + points) log points) for any layout of the points (clustered, coincident, on a
// line): a k-d tree of the distinct positions, each pixel's search starting from its
// neighbour's nearest point.
// `progress` is called from the calling thread only, about once per image row, with the
// fraction done; when it returns false the call throws pdsgen::Error(cancelled). `threads`
// (1 to kMaxThreads, else Error(invalid_argument, "threads")) share the rows; the image is
// bit-identical for every count. The same holds for rasterize_cells.
std::vector<float> rasterize_distance(const PointSet& points, const ProgressCallback& progress = {},
                                      int threads = 1);

// The heap bytes rasterize_distance() and rasterize_cells() hold besides the image they return,
// per point, at most: the bucket grid (per point its cell, its slot and a fill cursor, per cell
// a start offset: 32 bytes) and, where a search gives up, the k-d tree (per point its slot and
// coordinates, half a 64-byte node); cells adds its 4-byte value per point.
inline constexpr double kNearestIndexBytesPerPoint = 96;

// Cellular noise: each pixel takes the value of its nearest point (as above), a stable random
// number in [0, 1) derived from `seed` and the point's coordinates (not its index, so reordering
// a point list changes nothing). Ties between equidistant points go to the lower index.
std::vector<float> rasterize_cells(const PointSet& points, std::uint64_t seed,
                                   const ProgressCallback& progress = {}, int threads = 1);

// A full-rank dither mask.
struct ThresholdParams {
  // 2 or 3.
  int dimension = 2;
  // Pixels per axis, each 1 to kMaxImageSide, and at most 2^31 pixels in all; only the first
  // `dimension` entries are used. The mask is periodic on this grid (it tiles).
  std::array<int, 3> size{256, 256, 256};
  // 0 (the default): the mask's own choice (kDefaultMaskRadius). Otherwise the radius R of the
  // level that must be exactly a maximal Poisson-disk set on the pixel lattice: pixel centres
  // pairwise >= R apart (torus metric) and every pixel within < R of one of them. Valid: 0, or
  // a finite R > 1 (at R <= 1 the set would hold every pixel). Levels below it (sparser) are
  // nested subsets of it; levels above it are denser lattice sets down to kDefaultMaskRadius,
  // then void-and-cluster.
  double radius = 0.0;
  std::uint64_t seed = 1;
  // Threads, 1 to kMaxThreads: the mask is bit-identical for every count. They share each
  // void-and-cluster stage's starting energies and, in 2D masks at least 128 pixels high,
  // the ranking itself (slabs of rows, mask_threshold.cpp); the lattice levels are built on
  // the calling thread.
  int threads = 1;

  // Throws pdsgen::Error(invalid_argument) naming the bad field: "dimension", "size[1]", "size"
  // (too many pixels in all), "radius" or "threads".
  void validate() const;
};

// The radius of the seed level when ThresholdParams::radius is 0: the densest lattice
// Poisson-disk level, from which void-and-cluster takes over (chosen by measurement, see
// mask_threshold.cpp).
inline constexpr double kDefaultMaskRadius = 3.0;

struct ThresholdMask {
  PixelGrid grid;
  // rank[i] for pixel i: a permutation of 0 .. pixels()-1. Thresholding at fraction f (pixels
  // with rank < f * N on) gives a blue-noise pattern with exactly floor(f * N) pixels on.
  std::vector<std::uint32_t> rank;
  // The number of pixels of the radius-R level: ranks below it form exactly the maximal
  // Poisson-disk set of radius `radius`.
  std::size_t radius_level = 0;
  double radius = 0.0;
};

// Builds a threshold mask. This work is based on: McCool & Fiume, "Hierarchical Poisson Disk
// Sampling Distributions" (1992) for the sparse levels (nested maximal Poisson-disk sets on the
// pixel lattice), and Ulichney, "The void-and-cluster method for dither array generation" (1993)
// for the dense ones, with a bounded Gaussian kernel (sigma 1.5), incremental energies and a
// tournament tree so that the cost is O(N * k) for k kernel pixels instead of O(N^2).
// Memory: estimated_peak_bytes(params), about 11 bytes per pixel in 2D at one thread (the ranks
// included); in 2D, threads add 1 byte per pixel and 256 KiB per slab of rows. Throws
// pdsgen::Error(invalid_argument) for bad parameters and (cancelled) when `progress` returns
// false; `progress` is called from the calling thread only.
ThresholdMask threshold_mask(const ThresholdParams& params, const ProgressCallback& progress = {});

// The most heap bytes threshold_mask(params) holds at once, the returned mask included: an upper
// bound from what it allocates (mask_threshold.cpp), for parameters that pass validate(). 3D
// masks also hold a kernel of up to 4.7 MB for the sparsest levels (a Gaussian of 12 pixels).
double estimated_peak_bytes(const ThresholdParams& params);

// A rank turned into a sample value: (rank + 0.5) / N for float types, and for `levels`
// integer levels (256 for uint8, 65536 for uint16) the level floor(rank * levels / N), so that
// every level holds N / levels pixels, +-1 (a flat histogram).
inline double rank_value(std::uint32_t rank, std::size_t pixels) {
  return (static_cast<double>(rank) + 0.5) / static_cast<double>(pixels);
}
inline std::uint32_t rank_level(std::uint32_t rank, std::size_t pixels, std::uint32_t levels) {
  return static_cast<std::uint32_t>(static_cast<std::uint64_t>(rank) * levels / pixels);
}

}  // namespace pdsgen
