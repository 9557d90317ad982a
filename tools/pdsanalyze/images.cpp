// The mask reader and picture writers (images.h): masks are read by pdsgen's image reader
// (pdsgen/io/read_image.h), pictures written by pdsanalyze's side of the image module
// (image_codec.h), loaded on first use.
#include "images.h"

#include <cstdint>
#include <utility>

#include <pdsgen/error.h>

#include "image_codec.h"
#include "pdsgen/io/read_image.h"

namespace pdsgen::analyze {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw Error(ErrorCode::io, "input", path + ": " + message);
}

// pdsanalyze's interface of the image module, loaded on the first image read or written;
// throws pdsgen::Error(io) about `path` when it cannot be loaded.
const detail::AnalyzeImageModule& image_module(const std::string& path) {
  static const io::detail::LoadedImageModule loaded =
      io::detail::load_image_module(detail::kAnalyzeImageModuleEntry);  // once
  if (loaded.module == nullptr) fail(path, loaded.error);
  return *static_cast<const detail::AnalyzeImageModule*>(loaded.module);
}

}  // namespace

Mask read_mask(const std::string& path, int atlas_depth, std::uint64_t max_pixels) {
  io::ImageGrid grid = io::read_image_grid(path, atlas_depth, max_pixels);
  Mask mask;
  mask.size = grid.size;
  mask.values = std::move(grid.values);
  mask.levels = grid.levels;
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
