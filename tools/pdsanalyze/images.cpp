// The mask reader and picture writers (images.h): files and slices here, OpenImageIO in the
// image module (image_codec.h), loaded on first use.
#include "images.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

#include <pdsgen/error.h>

#include "image_codec.h"
#include "image_headers.h"
#include "pdsgen/io/slice_counter.h"

namespace pdsgen::analyze {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw Error(ErrorCode::io, "input", path + ": " + message);
}

[[noreturn]] void refuse(const std::string& path, const std::string& message) {
  throw Error(ErrorCode::invalid_argument, "input", path + ": " + message);
}

// pdsanalyze's interface of the image module, loaded on the first image read or written;
// throws pdsgen::Error(io) about `path` when it cannot be loaded.
const detail::AnalyzeImageModule& image_module(const std::string& path) {
  static const io::detail::LoadedImageModule loaded =
      io::detail::load_image_module(detail::kAnalyzeImageModuleEntry);  // once
  if (loaded.module == nullptr) fail(path, loaded.error);
  return *static_cast<const detail::AnalyzeImageModule*>(loaded.module);
}

// Checks the header here and decodes in the module, which checks the declared size against
// `budget` pixels before anything is allocated.
detail::DecodedImage read_one(const std::string& path, std::uint64_t budget) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) fail(path, "is a directory");
  check_image_header(path, budget);
  const detail::AnalyzeImageModule& module = image_module(path);
  detail::DecodedImage image;
  detail::ImageModuleResult result;
  module.decode(path, budget, image, result);
  io::detail::throw_module_failure(result);
  return image;
}

bool exists(const std::string& path) {
  return std::ifstream(path).good();
}

// The counter of a slice pattern, or nullopt for a plain file name; any other '%' in the file
// name is refused (a '%' in a directory is literal).
std::optional<io::SliceCounter> find_counter(const std::string& path) {
  std::string error;
  const std::optional<io::SliceCounter> counter = io::find_slice_counter(path, error);
  if (!error.empty()) refuse(path, error);
  return counter;
}

}  // namespace

Mask read_mask(const std::string& path, int atlas_depth, std::uint64_t max_pixels) {
  Mask mask;
  if (const std::optional<io::SliceCounter> counter = find_counter(path)) {
    std::vector<detail::DecodedImage> slices;
    std::uint64_t budget = max_pixels;
    for (int z = 0; z < std::numeric_limits<int>::max(); ++z) {
      const std::string name = io::slice_name(path, *counter, z);
      if (!exists(name)) break;
      slices.push_back(read_one(name, budget));
      const detail::DecodedImage& s = slices.back();
      if (s.width != slices[0].width || s.height != slices[0].height ||
          s.levels != slices[0].levels)
        fail(name, "slice size or type differs from slice 0");
      budget -= s.values.size();
    }
    if (slices.empty()) fail(path, "no slice found (slice 0 is missing)");
    mask.size = {static_cast<std::size_t>(slices[0].width),
                 static_cast<std::size_t>(slices[0].height), slices.size()};
    mask.levels = slices[0].levels;
    mask.values.reserve(max_pixels - budget);
    for (const detail::DecodedImage& s : slices)
      mask.values.insert(mask.values.end(), s.values.begin(), s.values.end());
    return mask;
  }
  detail::DecodedImage img = read_one(io::literal_name(path), max_pixels);
  mask.levels = img.levels;
  if (atlas_depth <= 0) {
    mask.size = {static_cast<std::size_t>(img.width), static_cast<std::size_t>(img.height), 1};
    mask.values = std::move(img.values);
    return mask;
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
  mask.size = {w, h, static_cast<std::size_t>(atlas_depth)};
  mask.values.resize(w * h * atlas_depth);
  for (std::size_t z = 0; z < mask.size[2]; ++z) {
    const std::size_t x0 = (z % columns) * w, y0 = (z / columns) * h;
    for (std::size_t y = 0; y < h; ++y)
      for (std::size_t x = 0; x < w; ++x)
        mask.values[(z * h + y) * w + x] = img.values[(y0 + y) * img.width + x0 + x];
  }
  return mask;
}

void write_mask(const std::string& path, const Mask& mask) {
  if (mask.size[2] != 1) throw Error(ErrorCode::invalid_argument, "mask", "write_mask: 2D only");
  detail::ImageModuleResult result;
  image_module(path).write_mask(path, mask, result);
  io::detail::throw_module_failure(result);
}

void write_grey_image(const std::string& path, int width, int height,
                      const std::vector<std::uint8_t>& pixels) {
  detail::ImageModuleResult result;
  image_module(path).write_grey_image(path, width, height, pixels, result);
  io::detail::throw_module_failure(result);
}

void write_staged_grey_image(const std::string& temporary, const std::string& destination,
                             int width, int height, const std::vector<std::uint8_t>& pixels) {
  detail::ImageModuleResult result;
  image_module(destination)
      .write_staged_grey_image(temporary, destination, width, height, pixels, result);
  io::detail::throw_module_failure(result);
}

}  // namespace pdsgen::analyze
