// The boundary between pdsgen and its image module (pdsgen_image.so), the shared object that
// holds the OpenImageIO writers. pdsgen loads it with dlopen only when it writes an image, so
// that a run without images does not load OpenImageIO's few hundred shared libraries (most of
// a run's start-up otherwise).
//
// Both sides are built from this tree with the same compiler, so the interface passes C++
// types; the entry point checks that the module is from the same pdsgen version. Exceptions do
// not cross the boundary: the module reports failures in an ImageModuleResult.
#pragma once

#include <cstdint>
#include <new>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "image_writer.h"
#include "pdsgen/error.h"

namespace pdsgen::io::detail {

// Bumped whenever anything below, or pdsanalyze's interface (tools/pdsanalyze/image_codec.h),
// changes.
inline constexpr int kImageModuleAbi = 3;
inline constexpr const char* kImageModuleEntry = "pdsgen_image_module";

// What the module uses of the process that loads it (one registry of temporaries, so that an
// interrupt removes the module's files too).
struct ImageModuleHost {
  int (*open_temporary)(const std::string& path) = nullptr;
};

struct ImageModuleResult {
  bool ok = true;
  bool out_of_memory = false;
  ErrorCode code = ErrorCode::io;
  std::string field;
  std::string message;
};

// One decoded image: its first channel, integer images as their stored values.
struct DecodedImage {
  int width = 0, height = 0;
  std::uint64_t levels = 0;  // 256 or 65536 for integer images, 0 for float ones
  std::vector<double> values;
};

struct ImageModule {
  // write_image_file() of image_writer.h.
  void (*write_image_file)(const ImageFile& file, int width, int height, int channels,
                           const float* values, const Provenance& provenance,
                           const std::vector<std::pair<std::string, std::string>>& extra,
                           ImageModuleResult& result) = nullptr;
  // Decodes `path` (PNG, TIFF or OpenEXR; its header checked first, image_headers.h) when it
  // declares at most `max_pixels` pixels and kMaxBytesPerPixel * `max_pixels` bytes decoded.
  void (*decode_image)(const std::string& path, std::uint64_t max_pixels, DecodedImage& image,
                       ImageModuleResult& result) = nullptr;
};

// The module's decoder (image_decoder.cpp), the function behind ImageModule::decode_image.
void decode_image(const std::string& path, std::uint64_t max_pixels, DecodedImage& image,
                  ImageModuleResult& result);

// The loading side of decode_image: loads the module on first use and throws pdsgen::Error
// (io, field "input") naming `path` when it cannot, or what the decoder threw.
DecodedImage decode_image_file(const std::string& path, std::uint64_t max_pixels);

// The module's entry points (extern "C"): kImageModuleEntry returns an ImageModule, pdsanalyze's
// its own interface; nullptr when `abi` or `version` (PDSGEN_VERSION_STRING) is not the module's.
using ImageModuleEntry = const void* (*)(int abi, const char* version, const ImageModuleHost* host);

// The module's side of an entry point: whether `abi`, `version` and `host` are usable, and if
// so, keeps `host` for the module's calls.
bool accept_host(int abi, const char* version, const ImageModuleHost* host);

// The interface behind `entry` (an ImageModuleEntry), the module loaded on first use (see
// image_loader.cpp for where it is looked for); nullptr with why in `error` when it is missing,
// from another version, or cannot be loaded.
struct LoadedImageModule {
  const void* module = nullptr;
  std::string error;
};
LoadedImageModule load_image_module(const char* entry);

// The module's side of a call: runs `work`, recording in `result` what it throws, whose
// message, for an exception that is no pdsgen::Error, `describe` makes from what().
template <class Work, class Describe>
void run_in_module(ImageModuleResult& result, const std::string& field, Work&& work,
                   Describe&& describe) noexcept {
  try {
    work();
  } catch (const Error& error) {
    result = {false, false, error.code(), error.field(), error.what()};
  } catch (const std::bad_alloc&) {
    result = {false, true, ErrorCode::io, field, "out of memory"};
  } catch (const std::exception& error) {
    result = {false, false, ErrorCode::io, field, describe(error.what())};
  }
}

// The loading side: throws what the module recorded (nothing when it succeeded).
inline void throw_module_failure(const ImageModuleResult& result) {
  if (result.ok) return;
  if (result.out_of_memory) throw std::bad_alloc();
  throw Error(result.code, result.field, result.message);
}

}  // namespace pdsgen::io::detail
