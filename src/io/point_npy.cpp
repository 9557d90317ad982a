// .npy point lists: NumPy format version 1.0, dtype '<f8', C order, shape (N, d); np.load reads
// it. The format has no room for metadata (NumPy rejects extra header keys), so .npy carries no
// provenance: write a .json beside it when that matters.
#include <cstdint>
#include <cstring>

#include <fmt/format.h>

#include "file_writer.h"
#include "point_writers.h"

namespace pdsgen::io::detail {

void write_npy_points(FileWriter& file, const PointSet& points, bool normalize) {
  std::string dict = fmt::format("{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, {}), }}",
                                 points.size(), points.dimension);
  // Magic (6) + version (2) + header length (2) + dict + padding + '\n' is a multiple of 64,
  // as NumPy writes it, so the data starts aligned.
  const std::size_t unpadded = 10 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict.push_back('\n');
  std::string header = "\x93NUMPY";
  header.push_back('\x01');
  header.push_back('\x00');
  header.push_back(static_cast<char>(dict.size() & 0xff));
  header.push_back(static_cast<char>(dict.size() >> 8));
  header += dict;

  file.write(header);
  std::string block;
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int axis = 0; axis < points.dimension; ++axis) {
      append_little_endian(block, coordinate(points, i, axis, normalize));
    }
    write_if_full(file, block);
  }
  file.write(block);
  file.close();
}

}  // namespace pdsgen::io::detail
