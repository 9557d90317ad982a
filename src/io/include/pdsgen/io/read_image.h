// Reading images as grids of values: the first channel of a PNG (8 or 16 bit), TIFF or OpenEXR
// file, of numbered slices (a 3D grid), or of an atlas. pdsanalyze reads masks with it, pdsgen
// its --density and --radius-map maps. OpenImageIO decodes in the image module, loaded on the
// first read (a run that reads no image loads no image library).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace pdsgen::io {

// The most pixels read_image_grid reads (all slices together): 2^28, e.g. 16384 x 16384 or
// 512 x 512 x 1024.
inline constexpr std::uint64_t kMaxImagePixels = std::uint64_t{1} << 28;

// A 2D (size[2] == 1) or 3D grid of values, x fastest, then y (image rows, top first), then z.
struct ImageGrid {
  std::array<std::size_t, 3> size{1, 1, 1};
  std::vector<double> values;
  // Integer images: 256 (8 bit) or 65536 (16 bit), the values being the stored integers;
  // 0 for float images, whose values are as stored.
  std::uint64_t levels = 0;
};

// Reads the first channel. A file name holding one printf-style counter ("vol_%03d.png": %d,
// %Nd or %0Nd, N up to 32) reads slices 0, 1, ... until the next is missing; any other '%' in
// the file name is refused (one in a directory is literal). `atlas_depth` > 0 splits one image
// into that many slices laid left to right, top to bottom in ceil(sqrt(D)) columns (pdsgen's
// --layout atlas). Each image's declared size is checked before its pixels are allocated: more
// than `max_pixels` in all is refused.
// Throws pdsgen::Error (field "input") naming the file: io when a file cannot be opened or
// decoded or is no atlas of `atlas_depth` slices, invalid_argument for a bad pattern, a slice
// pattern with an atlas depth, or more than `max_pixels`.
ImageGrid read_image_grid(const std::string& path, int atlas_depth = 0,
                          std::uint64_t max_pixels = kMaxImagePixels);

}  // namespace pdsgen::io
