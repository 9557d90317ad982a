// Reading --density and --radius-map files (spacing_map.h).
#include "spacing_map.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <fmt/format.h>

#include "pdsgen/error.h"
#include "pdsgen/io/read_image.h"

namespace pdsgen::cli {
namespace {

// Texel i as the CLI names it, (x, y[, z]) with y the image row, or as NumPy indexes it.
std::string texel_name(const std::array<std::size_t, 3>& size, int dimension, std::size_t i,
                       bool array_order) {
  const std::size_t x = i % size[0], y = i / size[0] % size[1], z = i / (size[0] * size[1]);
  if (array_order) {
    return dimension == 2 ? fmt::format("element [{}, {}]", y, x)
                          : fmt::format("element [{}, {}, {}]", z, y, x);
  }
  return dimension == 2 ? fmt::format("texel ({}, {})", x, y)
                        : fmt::format("texel ({}, {}, {})", x, y, z);
}

std::string fnv1a64(const std::vector<float>& values) {
  std::uint64_t hash = 14695981039346656037ull;
  for (const float value : values) {
    std::uint32_t bits;
    std::memcpy(&bits, &value, sizeof bits);
    for (int byte = 0; byte < 4; ++byte) {
      hash ^= (bits >> (8 * byte)) & 0xff;
      hash *= 1099511628211ull;
    }
  }
  return fmt::format("fnv1a64:{:016x}", hash);
}

}  // namespace

const char* map_option(SpacingKind kind) {
  return kind == SpacingKind::density ? "--density" : "--radius-map";
}

const char* map_field(SpacingKind kind) {
  return kind == SpacingKind::density ? "density" : "radius_map";
}

MapFacts check_spacing_values(const SpacingMap& map, int dimension, double radius,
                              const std::string& field, const std::string& prefix,
                              bool array_order) {
  const auto refuse = [&](const std::string& message) {
    throw Error(ErrorCode::invalid_argument, field, prefix + message);
  };
  const auto texel = [&](std::size_t i) { return texel_name(map.size, dimension, i, array_order); };
  float low = INFINITY, high = 0;
  for (std::size_t i = 0; i < map.values.size(); ++i) {
    const float value = map.values[i];
    if (!std::isfinite(value)) {
      refuse(fmt::format("{} is {}: a map must be finite", texel(i), value));
    }
    if (map.kind == SpacingKind::density && value < 0) {
      refuse(fmt::format("{} is {}: densities must be >= 0", texel(i), value));
    }
    if (map.kind == SpacingKind::radius && !(value > 0)) {
      refuse(fmt::format("{} is {}: radii must be > 0", texel(i), value));
    }
    low = std::min(low, value);
    high = std::max(high, value);
  }
  MapFacts facts;
  if (map.kind == SpacingKind::density) {
    if (!(high > 0)) refuse("every texel is 0: no point could be placed");
    facts.smallest_radius = radius / std::pow(static_cast<double>(high), 1.0 / dimension);
  } else {
    facts.smallest_radius = low;
  }
  if (map.radius_max > 0) facts.smallest_radius = std::min(facts.smallest_radius, map.radius_max);
  facts.hash = fnv1a64(map.values);
  return facts;
}

LoadedMap load_spacing_map(const MapFile& file, const SamplerParams& params, double radius_max) {
  const std::string field = map_field(file.kind);
  const std::uint64_t max_texels =
      std::min<std::uint64_t>(io::kMaxImagePixels, params.max_memory_bytes / kMapReadBytesPerTexel);
  io::ImageGrid grid;
  try {
    grid = io::read_image_grid(file.path, file.atlas_depth, max_texels);
  } catch (const Error& e) {
    // The reader names the file; the option goes in front (io errors are printed as they are).
    if (e.code() == ErrorCode::io) {
      throw Error(ErrorCode::io, field, std::string(map_option(file.kind)) + ": " + e.what());
    }
    throw Error(e.code(), field, e.what());
  }
  if (params.dimension == 2 && grid.size[2] > 1) {
    throw Error(ErrorCode::invalid_argument, field,
                fmt::format("{}: a 3D map ({} slices) for a 2D tile", file.path, grid.size[2]));
  }
  auto map = std::make_shared<SpacingMap>();
  map->kind = file.kind;
  map->size = grid.size;
  map->radius_max = radius_max;
  map->values.resize(grid.values.size());
  // Integer images span [0, 1]: 8-bit 255 and 16-bit 65535 are 1 (v / 255.0 in NumPy gives
  // the same floats).
  const double top = grid.levels > 0 ? static_cast<double>(grid.levels - 1) : 1.0;
  for (std::size_t i = 0; i < grid.values.size(); ++i) {
    map->values[i] = static_cast<float>(grid.values[i] / top);
  }
  LoadedMap loaded;
  static_cast<MapFacts&>(loaded) =
      check_spacing_values(*map, params.dimension, params.radius, field, file.path + ": ");
  loaded.map = std::move(map);
  return loaded;
}

}  // namespace pdsgen::cli
