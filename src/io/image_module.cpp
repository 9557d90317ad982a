// The image module's side of image_module.h: its entry point, and open_temporary() forwarded to
// the loading process's registry (the module has no registry of its own).
#include "image_module.h"

#include <cstring>
#include <new>

#include "pdsgen/io/temporary_files.h"
#include "pdsgen/version.h"

namespace pdsgen::io {
namespace {

detail::ImageModuleHost host;

void write_image(const detail::ImageFile& file, int width, int height, int channels,
                 const float* values, const Provenance& provenance,
                 const std::vector<std::pair<std::string, std::string>>& extra,
                 detail::ImageModuleResult& result) {
  try {
    detail::write_image_file(file, width, height, channels, values, provenance, extra);
  } catch (const Error& error) {
    result = {false, false, error.code(), error.field(), error.what()};
  } catch (const std::bad_alloc&) {
    result = {false, true, ErrorCode::io, "output", "out of memory"};
  } catch (const std::exception& error) {
    result = {false, false, ErrorCode::io, "output",
              "cannot write '" + file.destination + "': " + error.what()};
  }
}

const detail::ImageModule module{&write_image};

}  // namespace

int open_temporary(const std::string& path) {
  return host.open_temporary(path);
}

}  // namespace pdsgen::io

extern "C" __attribute__((visibility("default"))) const pdsgen::io::detail::ImageModule*
pdsgen_image_module(int abi, const char* version, const pdsgen::io::detail::ImageModuleHost* host) {
  if (abi != pdsgen::io::detail::kImageModuleAbi ||
      std::strcmp(version, PDSGEN_VERSION_STRING) != 0 || host == nullptr ||
      host->open_temporary == nullptr) {
    return nullptr;
  }
  pdsgen::io::host = *host;
  return &pdsgen::io::module;
}
