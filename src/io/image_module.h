// The boundary between pdsgen and its image module (pdsgen_image.so), the shared object that
// holds the OpenImageIO writers. pdsgen loads it with dlopen only when it writes an image, so
// that a run without images does not load OpenImageIO's few hundred shared libraries (most of
// a run's start-up otherwise).
//
// Both sides are built from this tree with the same compiler, so the interface passes C++
// types; the entry point checks that the module is from the same pdsgen version. Exceptions do
// not cross the boundary: the module reports failures in an ImageModuleResult.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "image_writer.h"
#include "pdsgen/error.h"

namespace pdsgen::io::detail {

// Bumped whenever anything below changes.
inline constexpr int kImageModuleAbi = 1;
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

struct ImageModule {
  // write_image_file() of image_writer.h.
  void (*write_image_file)(const ImageFile& file, int width, int height, int channels,
                           const float* values, const Provenance& provenance,
                           const std::vector<std::pair<std::string, std::string>>& extra,
                           ImageModuleResult& result) = nullptr;
};

// The module's entry point (extern "C", named kImageModuleEntry): nullptr when `abi` or
// `version` (PDSGEN_VERSION_STRING) is not the module's own.
using ImageModuleEntry = const ImageModule* (*)(int abi, const char* version,
                                                const ImageModuleHost* host);

}  // namespace pdsgen::io::detail
