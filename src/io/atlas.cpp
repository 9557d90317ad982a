// The atlas layout of a volume (image_writer.h): slices side by side in one 2D image. Apart
// from the image writers so that pdsgen's output code needs no image library.
#include <algorithm>
#include <cmath>

#include "image_writer.h"

namespace pdsgen::io::detail {

std::vector<float> atlas_of(const Raster& raster, int& width, int& height, int& columns) {
  columns = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(raster.depth))));
  while (columns * columns < raster.depth) ++columns;  // guard sqrt's rounding
  while ((columns - 1) * (columns - 1) >= raster.depth && columns > 1) --columns;
  const int rows = (raster.depth + columns - 1) / columns;
  width = columns * raster.width;
  height = rows * raster.height;
  const std::size_t c = raster.channels;
  std::vector<float> atlas(static_cast<std::size_t>(width) * height * c, 0.0f);
  for (int z = 0; z < raster.depth; ++z) {
    const int x0 = (z % columns) * raster.width;
    const int y0 = (z / columns) * raster.height;
    const float* slice = raster.slice(z);
    for (int y = 0; y < raster.height; ++y) {
      std::copy(slice + static_cast<std::size_t>(y) * raster.width * c,
                slice + static_cast<std::size_t>(y + 1) * raster.width * c,
                atlas.begin() + (static_cast<std::size_t>(y0 + y) * width + x0) * c);
    }
  }
  return atlas;
}

}  // namespace pdsgen::io::detail
