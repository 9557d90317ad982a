// Writing mask rasters as image files through OpenImageIO: 2D images, 3D volumes as per-slice
// files, and 3D volumes as one atlas image.
#pragma once

#include <string>
#include <vector>

#include "pdsgen/io/formats.h"
#include "pdsgen/io/provenance.h"

namespace pdsgen::io::detail {

// An image in memory: width x height x depth pixels (depth 1 in 2D) of `channels` interleaved
// values, x fastest, then y (rows, top first), then z. Writers convert the values to the type
// (OpenImageIO clamps integer types to [0, 1] and rounds).
struct Raster {
  int width = 0;
  int height = 0;
  int depth = 1;
  int channels = 1;
  std::vector<float> values;

  const float* slice(int z) const {
    return values.data() + static_cast<std::size_t>(z) * width * height * channels;
  }
};

struct ImageFile {
  std::string path;         // where to write (a staged temporary)
  std::string destination;  // the user's name, for messages
  Format format = Format::png;
  SampleType type = SampleType::uint8;
};

// Writes one image of width x height pixels of `channels` interleaved values (rows top first),
// scaled to the type's range, with the provenance as metadata plus `extra` (key, value) pairs.
// Channels are named Y (one), R G (two), R G B (three) or R G B A (four).
// Throws pdsgen::Error(io) on failure. Defined in the image module by image_writer.cpp, and in
// pdsgen_io by image_loader.cpp, which loads the module and forwards the call to it.
void write_image_file(const ImageFile& file, int width, int height, int channels,
                      const float* values, const Provenance& provenance,
                      const std::vector<std::pair<std::string, std::string>>& extra);

// The atlas of a volume: slices left to right, top to bottom, ceil(sqrt(depth)) columns; unused
// cells are 0. Returns the image and sets its size.
std::vector<float> atlas_of(const Raster& raster, int& width, int& height, int& columns);

}  // namespace pdsgen::io::detail
