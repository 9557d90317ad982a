// Small JSON helpers shared by the .json point format and the CLI's --json summary. pdsgen writes
// JSON but never reads it. Strings go through nlohmann's serializer (json.cpp); numbers are
// written with fmt's shortest round-trip form, locale-independent (nlohmann would print 512 as
// 512.0), and the layout is fixed by the writers so the same run gives the same bytes.
#pragma once

#include <string>
#include <string_view>

#include "pdsgen/sampler.h"

namespace pdsgen::io {

// `text` as a JSON string literal, quotes included. Bytes that are not valid UTF-8 become
// U+FFFD (one per invalid sequence), so the result is always valid JSON.
std::string json_string(std::string_view text);

// A JSON object with the sampling parameters: dimension, tile (array), radius, seed, boundary,
// stop, and time or count when they apply.
// With `input` (points read with --input), "input": FILE takes the place of the stop rule.
// With a map (params.spacing): "density" or "radius_map": `map_path`, "map_size", "map_hash":
// `map_hash`, "radius_max" when given and "conflict", after the boundary.
std::string json_parameters(const SamplerParams& params, std::string_view input = {},
                            std::string_view map_path = {}, std::string_view map_hash = {});

}  // namespace pdsgen::io
