// Provenance: what every output that can carry metadata records about how it was made (tool
// version, seed, radius, tile, the full command line). It deliberately holds no timestamp, so the
// same command gives the same bytes.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "pdsgen/sampler.h"

namespace pdsgen::io {

struct Provenance {
  // "pdsgen 0.1.0".
  std::string software;
  // The command as a shell would need it to run again (arguments quoted where needed).
  std::string command_line;
  // The parameters the points were sampled with.
  SamplerParams params;
  // --input: the file the points were read from; then nothing was sampled and no stop rule
  // applies (the seed still derives cells values, the radius scales integer distances).
  std::string input;
  // With a map (params.spacing): the file it was read from and a hash of its texels.
  std::string map_path;
  std::string map_hash;
};

// Ordered (key, value) pairs, the same in every format: software, seed, radius, tile, boundary,
// with a map its file (density or radius_map), map_size, map_hash, radius_max when given and
// conflict, then stop (and time or count) or, for points read with --input, input, then command.
// Numbers use the shortest text that reads back exactly.
std::vector<std::pair<std::string, std::string>> provenance_fields(const Provenance& provenance);

// "512x512" or "16x16x8".
std::string tile_text(const SamplerParams& params);

// The inverse of tile_text, the one grammar of --tile for both command lines and of the
// pdsgen:tile comment: "N", "WxH" or "WxHxD", 1 to 3 positive finite numbers (from_chars: no
// locale, no sign, no blanks) with 'x' or 'X' between them. Throws pdsgen::Error
// (invalid_argument, "tile") whose message quotes `text`.
std::vector<double> parse_tile(const std::string& text);

std::string_view name(Boundary boundary);  // "periodic", "bounded"
std::string_view name(StopRule stop);      // "saturation", "time", "count"

}  // namespace pdsgen::io
