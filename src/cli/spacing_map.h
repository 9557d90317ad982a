// --density and --radius-map: the map file named on the command line, read into the sampler's
// SpacingMap (pdsgen/sampler.h). Parsing only records the file; run() reads it, through the
// image reader (pdsgen/io/read_image.h) and so the image module, before anything is sampled.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "pdsgen/sampler.h"

namespace pdsgen::cli {

// The heap reading a map may hold per texel at its peak: the decoded slices and their
// concatenation as doubles (8 + 8), one slice's decoding buffer and the float texels (4 + 4).
inline constexpr std::uint64_t kMapReadBytesPerTexel = 24;

// What the command line says about the map.
struct MapFile {
  std::string path;  // empty: no map
  SpacingKind kind = SpacingKind::density;
  int atlas_depth = 0;  // --map-depth: the file is an atlas of this many slices (3D)
};

// The option of a map kind: "--density" or "--radius-map"; and the library field the CLI uses
// for it ("density", "radius_map"), which diagnostics.cpp maps back to the option.
const char* map_option(SpacingKind kind);
const char* map_field(SpacingKind kind);

// What outputs and warnings need to know of a map.
struct MapFacts {
  // "fnv1a64:" and 16 hex digits: FNV-1a over the texels as little-endian float32, x fastest;
  // recorded in the outputs so that a file names the map it was made with.
  std::string hash;
  // The smallest radius anywhere (interpolation stays within the texels' range).
  double smallest_radius = 0;
};

// Checks the texels of `map` (values, kind, radius_max; size as given) for a tile of
// `dimension` at reference radius `radius`: throws pdsgen::Error(invalid_argument, `field`,
// `prefix` + why) naming the first texel that is not finite, a negative density, a radius
// <= 0, or a density map that is 0 everywhere; a texel is "texel (x, y)" or, with
// `array_order`, NumPy's "element [y, x]". The CLI and the Python module share it.
MapFacts check_spacing_values(const SpacingMap& map, int dimension, double radius,
                              const std::string& field, const std::string& prefix,
                              bool array_order = false);

struct LoadedMap : MapFacts {
  std::shared_ptr<const SpacingMap> map;
};

// Reads `file` for a tile of `params` (dimension, radius) with `radius_max` (0: the default):
// the first channel; integer images as value / (2^bits - 1) (8-bit 255 is 1.0), float ones as
// stored; 2D images for 2D tiles, slices or an atlas for 3D ones. At most
// max_memory / kMapReadBytesPerTexel texels (and io::kMaxImagePixels) are read; the declared
// size is checked before anything is allocated. Throws pdsgen::Error naming the option
// (field map_field(kind)): io when the file cannot be read, invalid_argument for a map of
// another dimension, a value that is not finite, a negative density, a radius <= 0, a density
// map that is 0 everywhere.
LoadedMap load_spacing_map(const MapFile& file, const SamplerParams& params, double radius_max);

}  // namespace pdsgen::cli
