// Small JSON helpers shared by the .json point format and the CLI's --json summary. pdsgen writes
// JSON but never reads it, so a writer of strings and numbers is all it needs.
#pragma once

#include <string>
#include <string_view>

#include "pdsgen/sampler.h"

namespace pdsgen::io {

// `text` as a JSON string literal, quotes included.
std::string json_string(std::string_view text);

// A JSON object with the sampling parameters: dimension, tile (array), radius, seed, boundary,
// stop, and time or count when they apply.
// With `input` (points read with --input), "input": FILE takes the place of the stop rule.
std::string json_parameters(const SamplerParams& params, std::string_view input = {});

}  // namespace pdsgen::io
