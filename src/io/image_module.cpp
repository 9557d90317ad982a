// The image module's side of image_module.h: its entry point, and open_temporary() forwarded to
// the loading process's registry (the module has no registry of its own).
#include "image_module.h"

#include <cstring>

#include "pdsgen/io/temporary_files.h"
#include "pdsgen/version.h"

namespace pdsgen::io {
namespace {

detail::ImageModuleHost host;

void write_image(const detail::ImageFile& file, int width, int height, int channels,
                 const float* values, const Provenance& provenance,
                 const std::vector<std::pair<std::string, std::string>>& extra,
                 detail::ImageModuleResult& result) {
  detail::run_in_module(
      result, "output",
      [&] { detail::write_image_file(file, width, height, channels, values, provenance, extra); },
      [&](const char* what) { return "cannot write '" + file.destination + "': " + what; });
}

const detail::ImageModule module{&write_image, &detail::decode_image};

}  // namespace

int open_temporary(const std::string& path) {
  return host.open_temporary(path);
}

namespace detail {

bool accept_host(int abi, const char* version, const ImageModuleHost* loader) {
  if (abi != kImageModuleAbi || std::strcmp(version, PDSGEN_VERSION_STRING) != 0 ||
      loader == nullptr || loader->open_temporary == nullptr) {
    return false;
  }
  host = *loader;
  return true;
}

}  // namespace detail
}  // namespace pdsgen::io

extern "C" __attribute__((visibility("default"))) const void* pdsgen_image_module(
    int abi, const char* version, const pdsgen::io::detail::ImageModuleHost* host) {
  return pdsgen::io::detail::accept_host(abi, version, host) ? &pdsgen::io::module : nullptr;
}
