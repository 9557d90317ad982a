// The image grid reader (read_image.h): files, slices and atlases here, decoding in the image
// module (image_decoder.cpp), loaded on first use.
#include "pdsgen/io/read_image.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

#include "image_module.h"
#include "pdsgen/error.h"
#include "pdsgen/io/slice_counter.h"

namespace pdsgen::io {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw Error(ErrorCode::io, "input", path + ": " + message);
}

[[noreturn]] void refuse(const std::string& path, const std::string& message) {
  throw Error(ErrorCode::invalid_argument, "input", path + ": " + message);
}

// Decodes in the image module, which checks the header and the declared size against `budget`
// pixels before anything is allocated.
detail::DecodedImage read_one(const std::string& path, std::uint64_t budget) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) fail(path, "is a directory");
  return detail::decode_image_file(path, budget);
}

bool exists(const std::string& path) {
  return std::ifstream(path).good();
}

// The counter of a slice pattern, or nullopt for a plain file name; any other '%' in the file
// name is refused (a '%' in a directory is literal).
std::optional<SliceCounter> find_counter(const std::string& path) {
  std::string error;
  const std::optional<SliceCounter> counter = find_slice_counter(path, error);
  if (!error.empty()) refuse(path, error);
  return counter;
}

}  // namespace

ImageGrid read_image_grid(const std::string& path, int atlas_depth, std::uint64_t max_pixels) {
  ImageGrid grid;
  if (const std::optional<SliceCounter> counter = find_counter(path)) {
    // Both would name the slices; taking one silently would read a volume of another depth
    // than the caller asked for (found by fuzz_mask_image).
    if (atlas_depth > 0) {
      refuse(path, "names slices; an atlas depth (" + std::to_string(atlas_depth) +
                       ") splits one image, so give one or the other");
    }
    std::vector<detail::DecodedImage> slices;
    std::uint64_t budget = max_pixels;
    for (int z = 0; z < std::numeric_limits<int>::max(); ++z) {
      const std::string name = slice_name(path, *counter, z);
      if (!exists(name)) break;
      slices.push_back(read_one(name, budget));
      const detail::DecodedImage& s = slices.back();
      if (s.width != slices[0].width || s.height != slices[0].height ||
          s.levels != slices[0].levels)
        fail(name, "slice size or type differs from slice 0");
      budget -= s.values.size();
    }
    if (slices.empty()) fail(path, "no slice found (slice 0 is missing)");
    grid.size = {static_cast<std::size_t>(slices[0].width),
                 static_cast<std::size_t>(slices[0].height), slices.size()};
    grid.levels = slices[0].levels;
    grid.values.reserve(max_pixels - budget);
    for (const detail::DecodedImage& s : slices)
      grid.values.insert(grid.values.end(), s.values.begin(), s.values.end());
    return grid;
  }
  detail::DecodedImage img = read_one(literal_name(path), max_pixels);
  grid.levels = img.levels;
  if (atlas_depth <= 0) {
    grid.size = {static_cast<std::size_t>(img.width), static_cast<std::size_t>(img.height), 1};
    grid.values = std::move(img.values);
    return grid;
  }
  // 64-bit: atlas_depth may be as large as an int holds.
  const std::int64_t depth = atlas_depth;
  const auto columns = static_cast<std::int64_t>(std::ceil(std::sqrt(static_cast<double>(depth))));
  const std::int64_t rows = (depth + columns - 1) / columns;
  if (img.width % columns != 0 || img.height % rows != 0)
    fail(path, "a " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                   " image is not an atlas of " + std::to_string(atlas_depth) + " slices (" +
                   std::to_string(columns) + " columns, " + std::to_string(rows) + " rows)");
  // columns <= width and rows <= height here, so the slices fit in the image.
  const std::size_t w = img.width / columns, h = img.height / rows;
  grid.size = {w, h, static_cast<std::size_t>(atlas_depth)};
  grid.values.resize(w * h * atlas_depth);
  for (std::size_t z = 0; z < grid.size[2]; ++z) {
    const std::size_t x0 = (z % columns) * w, y0 = (z / columns) * h;
    for (std::size_t y = 0; y < h; ++y)
      for (std::size_t x = 0; x < w; ++x)
        grid.values[(z * h + y) * w + x] = img.values[(y0 + y) * img.width + x0 + x];
  }
  return grid;
}

}  // namespace pdsgen::io
