// The provenance fields every metadata-carrying format records, in one order and one spelling.
#include "pdsgen/io/provenance.h"

#include <charconv>
#include <cmath>

#include <fmt/format.h>

#include "pdsgen/error.h"
#include "pdsgen/io/names.h"

namespace pdsgen::io {

std::string tile_text(const SamplerParams& params) {
  std::string out;
  for (int axis = 0; axis < params.dimension; ++axis) {
    if (axis > 0) out += 'x';
    out += fmt::format("{}", params.extent[axis]);
  }
  return out;
}

std::vector<double> parse_tile(const std::string& text) {
  std::vector<double> extents;
  const char* p = text.data();
  const char* const end = text.data() + text.size();
  while (extents.size() < 3) {
    double value = 0;
    const auto [next, error] = std::from_chars(p, end, value);
    if (error != std::errc() || next == p || !(value > 0) || !std::isfinite(value)) break;
    extents.push_back(value);
    p = next;
    if (p == end) return extents;
    if (*p != 'x' && *p != 'X') break;
    ++p;
  }
  throw Error(ErrorCode::invalid_argument, "tile",
              "'" + text + "' is not N, WxH or WxHxD with positive numbers");
}

std::string_view name(Boundary boundary) {
  return name_in(kBoundaryNames, boundary);
}

std::string_view name(StopRule stop) {
  return name_in(kStopRuleNames, stop);
}

std::vector<std::pair<std::string, std::string>> provenance_fields(const Provenance& provenance) {
  const SamplerParams& p = provenance.params;
  std::vector<std::pair<std::string, std::string>> fields{
      {"software", provenance.software},           {"seed", fmt::format("{}", p.seed)},
      {"radius", fmt::format("{}", p.radius)},     {"tile", tile_text(p)},
      {"boundary", std::string(name(p.boundary))},
  };
  if (p.spacing) {
    const SpacingMap& map = *p.spacing;
    fields.emplace_back(std::string(name_in(kSpacingKindNames, map.kind)), provenance.map_path);
    std::string size;
    for (int axis = 0; axis < p.dimension; ++axis) {
      size += fmt::format("{}{}", axis ? "x" : "", map.size[axis]);
    }
    fields.emplace_back("map_size", size);
    fields.emplace_back("map_hash", provenance.map_hash);
    if (map.radius_max > 0) fields.emplace_back("radius_max", fmt::format("{}", map.radius_max));
    fields.emplace_back("conflict", std::string(name_in(kConflictNames, p.conflict)));
  }
  if (!provenance.input.empty()) {
    fields.emplace_back("input", provenance.input);
  } else {
    fields.emplace_back("stop", std::string(name(p.stop)));
    if (p.stop == StopRule::time) fields.emplace_back("time", fmt::format("{}", p.time));
    if (p.stop == StopRule::count) fields.emplace_back("count", fmt::format("{}", p.count));
  }
  fields.emplace_back("command", provenance.command_line);
  return fields;
}

}  // namespace pdsgen::io
