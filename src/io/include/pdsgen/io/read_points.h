// Reading point lists: .csv (header x,y[,z]), .txt (whitespace, no header), .ply (binary
// little-endian or ASCII, float or double x y [z], comment lines) and .npy (float64 or float32,
// shape N x d). Coordinates are in box units, as pdsgen writes them. The one parser of these
// formats: pdsgen --input (read_points) and pdsanalyze (read_point_file) both use it; the
// parse_ functions take the bytes in memory (the fuzz targets in tests/fuzz use them).
//
// Errors, the same for all four functions (the parse_ ones never report io):
//   pdsgen::Error(io, "input")                the file cannot be opened or read, or is a
//                                             directory, FIFO, device or socket;
//   pdsgen::Error(resource_limit, "input")    the file holds more than the limit;
//   pdsgen::Error(invalid_argument, "input")  bad content, or an extension other than
//                                             .csv .txt .ply .npy (case-insensitive).
// A content message says where the problem is, so a user can fix a file of a million lines:
//   "FILE:LINE: ..."       text formats, the PLY header and ASCII PLY vertices (1-based lines);
//   "FILE: vertex N: ..."  binary PLY (0-based vertex);
//   "FILE: row N: ..."     .npy data (0-based row); "FILE: header: ..." its header;
//   "FILE: ..."            whole-file problems (open, extension).
// Truncated binary files say "truncated: ..." after the vertex or row where the data runs out.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "pdsgen/sampler.h"

namespace pdsgen::io {

// The largest point list read (4 GiB: about 150 million 2D points as text), unless the caller
// gives a smaller limit (pdsgen's memory budget). Checked against a file's size before it is
// read, and while reading.
inline constexpr std::uint64_t kMaxPointFileBytes = std::uint64_t{4} << 30;

// The largest point list whose reading fits in `budget` bytes (at most kMaxPointFileBytes): the
// file's bytes plus the coordinates parsed from them, one point per 2d bytes of text ("0 0\n")
// at most, d doubles each, in a vector that may hold twice its size while it grows: 9 bytes of
// memory per byte of file whatever d. For readers that know nothing else of the job
// (pdsanalyze); pdsgen's estimate adds the rest of its job.
std::uint64_t point_file_limit(std::uint64_t budget);

// The path that stands for standard input, and its name in messages ("<stdin>:3: ...").
// Standard input has no extension: PLY and .npy are recognised by their magic, anything else is
// text, comma-separated when its first line that is not a comment holds a comma.
inline constexpr const char* kStandardInputPath = "-";
inline constexpr const char* kStandardInputName = "<stdin>";

// A point list as stored, before any check against a tile.
struct PointFile {
  int dimension = 2;              // 2 or 3: the csv header, the first line's field count, the
                                  // PLY properties (z present or not) or the .npy shape; 2 when
                                  // a text file holds no point
  std::vector<double> positions;  // interleaved x y [z], as stored (NaN and inf are kept)
  // From pdsgen's PLY provenance comments when present ("comment pdsgen:tile 512x512",
  // "comment pdsgen:normalized true"); text and .npy files carry none.
  std::optional<std::array<double, 3>> tile;
  bool normalized = false;
  // Coordinates stored as 32-bit floats (PLY float properties, .npy '<f4'): each may be half a
  // float's spacing away from the point it stands for.
  bool float_coordinates = false;
  std::size_t size() const { return dimension > 0 ? positions.size() / dimension : 0; }
};

// Reads `path`, inferring the dimension; the format follows the extension. A .csv may start
// with the header x,y or x,y,z (any case), which fixes the dimension; every point line must then
// have that many numbers. Blank lines and lines starting with '#' are skipped in text formats.
// Numbers are parsed with from_chars (no locale); values beyond the range of a double are an
// error. Binary data is decoded as little-endian on any host.
// Files are read as they are parsed: the first bad line ends the read. Only regular files and
// standard input are read (a FIFO or a device is an io error), at most `limit` bytes
// (resource_limit beyond: "FILE: larger than ..."); a line over 1 MiB is bad content.
PointFile read_point_file(const std::string& path, std::uint64_t limit = kMaxPointFileBytes);

// Reads `path` into a point set with the given dimension, box extents and boundary (radius 0,
// times 0). The file's dimension must equal `dimension` (reported at the csv header, the first
// point line, the PLY end_header line or the .npy header) and every coordinate must be finite
// and inside [0, extent) (reported at the point's line, vertex or row).
PointSet read_points(const std::string& path, int dimension, const std::array<double, 3>& extent,
                     Boundary boundary, std::uint64_t limit = kMaxPointFileBytes);

// read_point_file and read_points on bytes already in memory: `name` stands for the path, in
// the extension that picks the format and in the messages; nothing is opened.
PointFile parse_point_file(const std::string& name, std::string_view data);
PointSet parse_points(const std::string& name, std::string_view data, int dimension,
                      const std::array<double, 3>& extent, Boundary boundary);

}  // namespace pdsgen::io
