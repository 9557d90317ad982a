// .csv and .txt point lists. Numbers use fmt's shortest round-trip form ("{}"): reading a value
// back with strtod gives the same double, and the text does not depend on the C locale.
#include <fmt/format.h>

#include "file_writer.h"
#include "point_writers.h"

namespace pdsgen::io::detail {

void write_text_points(FileWriter& file, const PointSet& points, Format format, bool normalize) {
  const char separator = format == Format::csv ? ',' : ' ';
  const int d = points.dimension;
  // A named column only: in .txt a third number would read as z.
  const bool radii = format == Format::csv && !points.radii.empty();
  fmt::memory_buffer buffer;
  if (format == Format::csv) {
    fmt::format_to(std::back_inserter(buffer), "{}{}\n", d == 2 ? "x,y" : "x,y,z",
                   radii ? ",radius" : "");
  }
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int axis = 0; axis < d; ++axis) {
      if (axis > 0) buffer.push_back(separator);
      fmt::format_to(std::back_inserter(buffer), "{}", coordinate(points, i, axis, normalize));
    }
    if (radii) fmt::format_to(std::back_inserter(buffer), ",{}", points.radii[i]);
    buffer.push_back('\n');
    write_if_full(file, buffer);
  }
  file.write(buffer.data(), buffer.size());
  file.close();
}

}  // namespace pdsgen::io::detail
