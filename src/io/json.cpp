// JSON string escaping and the parameters object (RFC 8259).
#include "pdsgen/io/json.h"

#include <fmt/format.h>

#include "pdsgen/io/provenance.h"

namespace pdsgen::io {

std::string json_string(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<unsigned char>(c));
        } else {
          out += c;  // UTF-8 passes through unchanged
        }
    }
  }
  return out + "\"";
}

std::string json_parameters(const SamplerParams& p, std::string_view input) {
  std::string tile;
  for (int axis = 0; axis < p.dimension; ++axis) {
    tile += fmt::format("{}{}", axis ? ", " : "", p.extent[axis]);
  }
  std::string out = fmt::format(
      "{{\"dimension\": {}, \"tile\": [{}], \"radius\": {}, \"seed\": {}, \"boundary\": {}",
      p.dimension, tile, p.radius, p.seed, json_string(name(p.boundary)));
  if (!input.empty()) return out + fmt::format(", \"input\": {}}}", json_string(input));
  out += fmt::format(", \"stop\": {}", json_string(name(p.stop)));
  if (p.stop == StopRule::time) out += fmt::format(", \"time\": {}", p.time);
  if (p.stop == StopRule::count) out += fmt::format(", \"count\": {}", p.count);
  return out + "}";
}

}  // namespace pdsgen::io
