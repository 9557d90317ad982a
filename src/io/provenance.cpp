// The provenance fields every metadata-carrying format records, in one order and one spelling.
#include "pdsgen/io/provenance.h"

#include <fmt/format.h>

namespace pdsgen::io {

std::string tile_text(const SamplerParams& params) {
  std::string out;
  for (int axis = 0; axis < params.dimension; ++axis) {
    if (axis > 0) out += 'x';
    out += fmt::format("{}", params.extent[axis]);
  }
  return out;
}

std::string_view name(Boundary boundary) {
  return boundary == Boundary::periodic ? "periodic" : "bounded";
}

std::string_view name(StopRule stop) {
  switch (stop) {
    case StopRule::saturation:
      return "saturation";
    case StopRule::time:
      return "time";
    case StopRule::count:
      return "count";
  }
  return "?";
}

std::vector<std::pair<std::string, std::string>> provenance_fields(const Provenance& provenance) {
  const SamplerParams& p = provenance.params;
  std::vector<std::pair<std::string, std::string>> fields{
      {"software", provenance.software},           {"seed", fmt::format("{}", p.seed)},
      {"radius", fmt::format("{}", p.radius)},     {"tile", tile_text(p)},
      {"boundary", std::string(name(p.boundary))},
  };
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
