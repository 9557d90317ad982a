// .ply point lists: binary little-endian PLY 1.0 with a single "vertex" element, which Houdini
// and Blender import as a point cloud. Provenance goes into "comment" lines of the header.
// Values are encoded byte by byte, so the file is little-endian on any host.
#include <cstdint>
#include <cstring>

#include <fmt/format.h>

#include "file_writer.h"
#include "point_writers.h"

namespace pdsgen::io::detail {
namespace {

// PLY comments end at the line break; keep a multi-line value on one line.
std::string one_line(std::string text) {
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

}  // namespace

void write_ply_points(FileWriter& file, const PointSet& points, const Provenance& provenance,
                      SampleType type, bool normalize) {
  const bool doubles = type == SampleType::float64;
  const char* const axes[] = {"x", "y", "z"};
  std::string header = "ply\nformat binary_little_endian 1.0\n";
  for (const auto& [key, value] : provenance_fields(provenance)) {
    header += fmt::format("comment pdsgen:{} {}\n", key, one_line(value));
  }
  if (normalize) header += "comment pdsgen:normalized true\n";
  header += fmt::format("element vertex {}\n", points.size());
  for (int axis = 0; axis < points.dimension; ++axis) {
    header += fmt::format("property {} {}\n", doubles ? "double" : "float", axes[axis]);
  }
  const bool radii = !points.radii.empty();
  if (radii) header += fmt::format("property {} radius\n", doubles ? "double" : "float");
  header += "end_header\n";

  file.write(header);
  std::string block;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int axis = 0; axis < points.dimension; ++axis) {
      const double value = coordinate(points, i, axis, normalize);
      if (doubles) {
        append_little_endian(block, value);
      } else {
        append_little_endian(block, static_cast<float>(value));
      }
    }
    if (radii && doubles) append_little_endian(block, points.radii[i]);
    if (radii && !doubles) append_little_endian(block, static_cast<float>(points.radii[i]));
    write_if_full(file, block);
  }
  file.write(block);
  file.close();
}

}  // namespace pdsgen::io::detail
