// .json point lists: one object holding the provenance, the parameters and the points, so a
// script can read the file alone without knowing how it was made.
//
//   {"software": "pdsgen 0.1.0", "command": "...", "parameters": {...}, "normalized": false,
//    "count": 2, "points": [[x, y], [x, y]]}
//
// With a map, "radii": [r, r] follows: each point's radius, in box units.
#include <fmt/format.h>

#include "file_writer.h"
#include "pdsgen/io/json.h"
#include "point_writers.h"

namespace pdsgen::io::detail {

void write_json_points(FileWriter& file, const PointSet& points, const Provenance& provenance,
                       bool normalize) {
  fmt::memory_buffer buffer;
  auto out = std::back_inserter(buffer);
  fmt::format_to(out, "{{\n  \"software\": {},\n  \"command\": {},\n  \"parameters\": {},\n",
                 json_string(provenance.software), json_string(provenance.command_line),
                 json_parameters(provenance.params, provenance.input, provenance.map_path,
                                 provenance.map_hash));
  fmt::format_to(out, "  \"normalized\": {},\n  \"count\": {},\n  \"points\": [",
                 normalize ? "true" : "false", points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    fmt::format_to(out, "{}\n    [", i ? "," : "");
    for (int axis = 0; axis < points.dimension; ++axis) {
      fmt::format_to(out, "{}{}", axis ? ", " : "", coordinate(points, i, axis, normalize));
    }
    buffer.push_back(']');
    write_if_full(file, buffer);
  }
  fmt::format_to(out, "{}]", points.size() ? "\n  " : "");
  if (!points.radii.empty()) {
    fmt::format_to(out, ",\n  \"radii\": [");
    for (std::size_t i = 0; i < points.radii.size(); ++i) {
      fmt::format_to(out, "{}{}", i ? ", " : "", points.radii[i]);
      write_if_full(file, buffer);
    }
    buffer.push_back(']');
  }
  fmt::format_to(out, "\n}}\n");
  file.write(buffer.data(), buffer.size());
  file.close();
}

}  // namespace pdsgen::io::detail
