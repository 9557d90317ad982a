// JSON strings and the parameters object (RFC 8259).
#include "pdsgen/io/json.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "pdsgen/io/names.h"
#include "pdsgen/io/provenance.h"

namespace pdsgen::io {

std::string json_string(std::string_view text) {
  // nlohmann's serializer escapes what RFC 8259 requires and checks UTF-8; bytes that are not
  // UTF-8 (a file name on a Latin-1 file system, a raw argument) become U+FFFD, so the output
  // is always valid JSON. Valid UTF-8 passes through unescaped.
  return nlohmann::json(std::string(text))
      .dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
}

std::string json_parameters(const SamplerParams& p, std::string_view input,
                            std::string_view map_path, std::string_view map_hash) {
  std::string tile;
  for (int axis = 0; axis < p.dimension; ++axis) {
    tile += fmt::format("{}{}", axis ? ", " : "", p.extent[axis]);
  }
  std::string out = fmt::format(
      "{{\"dimension\": {}, \"tile\": [{}], \"radius\": {}, \"seed\": {}, \"boundary\": {}",
      p.dimension, tile, p.radius, p.seed, json_string(name(p.boundary)));
  if (p.spacing) {
    const SpacingMap& map = *p.spacing;
    std::string size;
    for (int axis = 0; axis < p.dimension; ++axis) {
      size += fmt::format("{}{}", axis ? ", " : "", map.size[axis]);
    }
    out += fmt::format(", {}: {}, \"map_size\": [{}], \"map_hash\": {}",
                       json_string(name_in(kSpacingKindNames, map.kind)), json_string(map_path),
                       size, json_string(map_hash));
    if (map.radius_max > 0) out += fmt::format(", \"radius_max\": {}", map.radius_max);
    out += fmt::format(", \"conflict\": {}", json_string(name_in(kConflictNames, p.conflict)));
  }
  if (!input.empty()) return out + fmt::format(", \"input\": {}}}", json_string(input));
  out += fmt::format(", \"stop\": {}", json_string(name(p.stop)));
  if (p.stop == StopRule::time) out += fmt::format(", \"time\": {}", p.time);
  if (p.stop == StopRule::count) out += fmt::format(", \"count\": {}", p.count);
  return out + "}";
}

}  // namespace pdsgen::io
