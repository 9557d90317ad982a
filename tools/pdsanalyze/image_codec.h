// pdsanalyze's interface to the image module (pdsgen_image.so, src/io/image_module.h): the
// writers of masks and pictures (masks are read through pdsgen/io/read_image.h), which pdsanalyze
// loads only when a run reads or writes an image, so that a point-list run loads no image library
// (OpenImageIO's dependencies start threads while they load, and a few hundred libraries cost
// start-up time and address space). Built into the module from image_codec.cpp; same rules as
// pdsgen's side.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "image_module.h"
#include "metrics_mask.h"

namespace pdsgen::analyze::detail {

inline constexpr const char* kAnalyzeImageModuleEntry = "pdsanalyze_image_module";

using io::detail::ImageModuleResult;

struct AnalyzeImageModule {
  // write_mask() and write_grey_image() of images.h.
  void (*write_mask)(const std::string& path, const Mask& mask,
                     ImageModuleResult& result) = nullptr;
  void (*write_grey_image)(const std::string& path, int width, int height,
                           const std::vector<std::uint8_t>& pixels,
                           ImageModuleResult& result) = nullptr;
  // write_staged_grey_image() of images.h.
  void (*write_staged_grey_image)(const std::string& temporary, const std::string& destination,
                                  int width, int height, const std::vector<std::uint8_t>& pixels,
                                  ImageModuleResult& result) = nullptr;
};

}  // namespace pdsgen::analyze::detail
