// The point-list writers, one per format (one .cpp each). Each writes `points` to `file` (a staged
// temporary, or standard output for text formats), closes it, and throws pdsgen::Error(io) on
// failure. With `normalize`, coordinates are divided by the tile extents.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>

#include "file_writer.h"
#include "pdsgen/io/formats.h"
#include "pdsgen/io/provenance.h"
#include "pdsgen/sampler.h"

namespace pdsgen::io::detail {

// .csv (comma-separated, header x,y[,z], then ,radius when the points have radii) or .txt
// (space-separated, no header, never radii).
void write_text_points(FileWriter& file, const PointSet& points, Format format, bool normalize);

void write_json_points(FileWriter& file, const PointSet& points, const Provenance& provenance,
                       bool normalize);

// `type` is SampleType::float32 or float64.
void write_ply_points(FileWriter& file, const PointSet& points, const Provenance& provenance,
                      SampleType type, bool normalize);

void write_npy_points(FileWriter& file, const PointSet& points, bool normalize);

// Coordinate `axis` of point `i`, divided by the extent when normalising.
inline double coordinate(const PointSet& points, std::size_t i, int axis, bool normalize) {
  const double value = points.point(i)[axis];
  return normalize ? value / points.extent[axis] : value;
}

// Appends a float or double as little-endian bytes, whatever the host's byte order.
template <typename T>
void append_little_endian(std::string& out, T value) {
  static_assert(sizeof(T) == 4 || sizeof(T) == 8);
  using Bits = std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>;
  Bits bits;
  std::memcpy(&bits, &value, sizeof bits);
  for (std::size_t byte = 0; byte < sizeof bits; ++byte) {
    out.push_back(static_cast<char>((bits >> (8 * byte)) & 0xff));
  }
}

// Writers fill `block` (a std::string or an fmt::memory_buffer) and hand it to the file in
// pieces of about 64 KiB: bounded memory for any size, few system calls.
template <typename Block>
void write_if_full(FileWriter& file, Block& block) {
  if (block.size() > (1u << 16)) {
    file.write(block.data(), block.size());
    block.clear();
  }
}

}  // namespace pdsgen::io::detail
