// The image module's pdsanalyze side (image_codec.h): the writing of masks and pictures through
// OpenImageIO (masks are decoded by pdsgen's side, image_decoder.cpp). Compiled into
// pdsgen_image.so, next to pdsgen's writers.
#include "image_codec.h"

#include <OpenImageIO/imageio.h>

#include <memory>

#include <pdsgen/error.h>

#include "pdsgen/io/staged_image.h"

namespace pdsgen::analyze::detail {
namespace {

void write_mask(const std::string& path, const Mask& mask) {
  const int w = static_cast<int>(mask.size[0]), h = static_cast<int>(mask.size[1]);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw Error(ErrorCode::io, "mask", path + ": " + OIIO::geterror());
  const OIIO::TypeDesc type = mask.levels == 256     ? OIIO::TypeDesc::UINT8
                              : mask.levels == 65536 ? OIIO::TypeDesc::UINT16
                                                     : OIIO::TypeDesc::FLOAT;
  bool ok = out->open(path, OIIO::ImageSpec(w, h, 1, type));
  if (type == OIIO::TypeDesc::FLOAT) {
    const std::vector<float> px(mask.values.begin(), mask.values.end());
    ok = ok && out->write_image(OIIO::TypeDesc::FLOAT, px.data());
  } else {
    std::vector<std::uint16_t> px(mask.values.size());
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint16_t>(mask.values[i]);
    // OIIO converts 16-bit input to the file's 8 bits by rescaling: give it v * 257.
    if (type == OIIO::TypeDesc::UINT8)
      for (auto& v : px) v = static_cast<std::uint16_t>(v * 257);
    ok = ok && out->write_image(OIIO::TypeDesc::UINT16, px.data());
  }
  if (!ok || !out->close()) throw Error(ErrorCode::io, "mask", path + ": " + out->geterror());
}

OIIO::ImageSpec grey_spec(int width, int height) {
  OIIO::ImageSpec spec(width, height, 1, OIIO::TypeDesc::UINT8);
  spec.attribute("Software", "pdsanalyze");
  return spec;
}

void write_grey_image(const std::string& path, int width, int height,
                      const std::vector<std::uint8_t>& pixels) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw Error(ErrorCode::io, "plot", path + ": " + OIIO::geterror());
  if (!out->open(path, grey_spec(width, height)) ||
      !out->write_image(OIIO::TypeDesc::UINT8, pixels.data()) || !out->close())
    throw Error(ErrorCode::io, "plot", path + ": " + out->geterror());
}

void write_staged_grey_image(const std::string& temporary, const std::string& destination,
                             int width, int height, const std::vector<std::uint8_t>& pixels) {
  const std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create("png");
  if (!out) throw Error(ErrorCode::io, "plot", destination + ": " + OIIO::geterror());
  io::write_staged_image(*out, temporary, destination, grey_spec(width, height),
                         OIIO::TypeDesc::UINT8, pixels.data());
}

// Other exceptions than pdsgen::Error are OpenImageIO's (or its libraries'), about `path`.
auto about(const std::string& path) {
  return [&path](const char* what) { return path + ": " + what; };
}

const AnalyzeImageModule module{
    [](const std::string& path, const Mask& mask, ImageModuleResult& result) {
      io::detail::run_in_module(
          result, "mask", [&] { write_mask(path, mask); }, about(path));
    },
    [](const std::string& path, int width, int height, const std::vector<std::uint8_t>& pixels,
       ImageModuleResult& result) {
      io::detail::run_in_module(
          result, "plot", [&] { write_grey_image(path, width, height, pixels); }, about(path));
    },
    [](const std::string& temporary, const std::string& destination, int width, int height,
       const std::vector<std::uint8_t>& pixels, ImageModuleResult& result) {
      io::detail::run_in_module(
          result, "plot",
          [&] { write_staged_grey_image(temporary, destination, width, height, pixels); },
          about(destination));
    },
};

}  // namespace
}  // namespace pdsgen::analyze::detail

extern "C" __attribute__((visibility("default"))) const void* pdsanalyze_image_module(
    int abi, const char* version, const pdsgen::io::detail::ImageModuleHost* host) {
  return pdsgen::io::detail::accept_host(abi, version, host) ? &pdsgen::analyze::detail::module
                                                             : nullptr;
}
