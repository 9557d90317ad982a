// pdsgen's side of image_module.h: write_image_file() loads the image module on first use,
// from the directory the install layout puts it in relative to the running executable, so that
// an installed tree can be moved and a build tree works as it is.
#include <dlfcn.h>
#include <unistd.h>

#include <filesystem>
#include <new>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "image_module.h"
#include "pdsgen/io/output.h"
#include "pdsgen/io/temporary_files.h"
#include "pdsgen/version.h"

namespace pdsgen::io::detail {
namespace {

// The executable's directory ("" when /proc is not mounted).
std::string executable_directory() {
  std::vector<char> buffer(4096);
  const ssize_t n = ::readlink("/proc/self/exe", buffer.data(), buffer.size());
  if (n <= 0 || static_cast<std::size_t>(n) >= buffer.size()) return "";
  std::string path(buffer.data(), static_cast<std::size_t>(n));
  return path.substr(0, path.find_last_of('/'));
}

// Where the module may be, first the install layout's place relative to the executable
// (PDSGEN_IMAGE_MODULE_FROM_BINDIR, "../lib/pdsgen/pdsgen_image.so"), then LIBDIR/pdsgen under
// the executable's parent and grandparent: the build tree keeps the module in its own
// LIBDIR/pdsgen, the parent of src/ (pdsgen) and the grandparent of tests/*/ (test programs).
std::vector<std::string> candidates() {
  const std::string dir = executable_directory();
  if (dir.empty()) return {};
  std::vector<std::string> paths;
  for (const char* relative :
       {"/" PDSGEN_IMAGE_MODULE_FROM_BINDIR, "/../" PDSGEN_IMAGE_MODULE_FROM_PREFIX,
        "/../../" PDSGEN_IMAGE_MODULE_FROM_PREFIX}) {
    paths.push_back(std::filesystem::path(dir + relative).lexically_normal());
  }
  return paths;
}

struct Loaded {
  const ImageModule* module = nullptr;
  std::string error;  // why there is none
};

int host_open_temporary(const std::string& path) {
  return open_temporary(path);
}

// Why no thread can start now ("" when one can). OpenImageIO's libraries start threads while
// they load (log4cplus, a dependency, in a static initialiser) and abort the process when they
// cannot (ulimit -u): a thread of our own finds out first.
std::string thread_failure() {
  try {
    std::thread([] {}).join();
    return "";
  } catch (const std::system_error& error) {
    return error.code().message();
  }
}

Loaded load() {
  const std::vector<std::string> paths = candidates();
  for (const std::string& path : paths) {
    if (::access(path.c_str(), F_OK) != 0) continue;
    if (const std::string why = thread_failure(); !why.empty()) {
      return {nullptr, "cannot load the image module: cannot start a thread (" + why +
                           "), which OpenImageIO needs (see ulimit -u)"};
    }
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      return {nullptr, "cannot load the image module " + path + ": " + dlerror()};
    }
    const auto entry = reinterpret_cast<ImageModuleEntry>(::dlsym(handle, kImageModuleEntry));
    static const ImageModuleHost host{&host_open_temporary};
    const ImageModule* module =
        entry ? entry(kImageModuleAbi, PDSGEN_VERSION_STRING, &host) : nullptr;
    if (module == nullptr) {
      return {nullptr, "the image module " + path +
                           " is not from pdsgen " PDSGEN_VERSION_STRING " (reinstall pdsgen)"};
    }
    return {module, ""};
  }
  return {nullptr,
          "the image module is missing: no " +
              (paths.empty() ? std::string(PDSGEN_IMAGE_MODULE_FROM_BINDIR) : paths.front()) +
              " (reinstall pdsgen)"};
}

const Loaded& loaded() {
  static const Loaded result = load();  // once, thread-safe
  return result;
}

}  // namespace

void write_image_file(const ImageFile& file, int width, int height, int channels,
                      const float* values, const Provenance& provenance,
                      const std::vector<std::pair<std::string, std::string>>& extra) {
  load_image_writer(file.destination);
  const Loaded& image = loaded();
  ImageModuleResult result;
  image.module->write_image_file(file, width, height, channels, values, provenance, extra, result);
  if (result.ok) return;
  if (result.out_of_memory) throw std::bad_alloc();
  throw Error(result.code, result.field, result.message);
}

}  // namespace pdsgen::io::detail

namespace pdsgen::io {

void load_image_writer(const std::string& destination) {
  const detail::Loaded& image = detail::loaded();
  if (image.module == nullptr) {
    throw Error(ErrorCode::io, "output", "cannot write '" + destination + "': " + image.error);
  }
}

}  // namespace pdsgen::io
