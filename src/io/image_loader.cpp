// pdsgen's side of image_module.h: write_image_file() and decode_image_file() load the image
// module on first use,
// from the directory the install layout puts it in relative to the running executable, so that
// an installed tree can be moved and a build tree works as it is.
#include <dlfcn.h>
#include <sys/mman.h>
#include <sys/resource.h>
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

// The address space that loading OpenImageIO's libraries takes, with a margin: about 440 MiB on
// Debian 12, four threads' stacks included, which log4cplus starts while it loads.
constexpr std::size_t kModuleAddressSpace = std::size_t{512} << 20;

// Why the address space left under ulimit -v is too small to load the module ("" when it is
// not, or there is no limit). Short of it, the libraries fail to map (a clean dlopen error),
// or they map but a thread their static initialisers start cannot get its stack, which
// aborts the process or leaves it waiting forever: a reservation of our own finds out first.
std::string address_space_failure() {
  rlimit limit{};
  if (::getrlimit(RLIMIT_AS, &limit) != 0 || limit.rlim_cur == RLIM_INFINITY) return "";
  void* probe = ::mmap(nullptr, kModuleAddressSpace, PROT_NONE,
                       MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (probe != MAP_FAILED) {
    ::munmap(probe, kModuleAddressSpace);
    return "";
  }
  return "cannot load the image module: OpenImageIO's libraries need about " +
         std::to_string(kModuleAddressSpace >> 20) + " MiB of address space, more than the " +
         std::to_string(limit.rlim_cur >> 20) + " MiB limit leaves (see ulimit -v)";
}

const LoadedImageModule& loaded() {
  static const LoadedImageModule result = load_image_module(kImageModuleEntry);  // once
  return result;
}

}  // namespace

LoadedImageModule load_image_module(const char* entry_name) {
  const std::vector<std::string> paths = candidates();
  for (const std::string& path : paths) {
    if (::access(path.c_str(), F_OK) != 0) continue;
    if (std::string why = address_space_failure(); !why.empty()) return {nullptr, std::move(why)};
    if (const std::string why = thread_failure(); !why.empty()) {
      return {nullptr, "cannot load the image module: cannot start a thread (" + why +
                           "), which OpenImageIO needs (see ulimit -u)"};
    }
    // A second entry point of the same file gets the handle of the first.
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      return {nullptr, "cannot load the image module " + path + ": " + dlerror()};
    }
    const auto entry = reinterpret_cast<ImageModuleEntry>(::dlsym(handle, entry_name));
    static const ImageModuleHost host{&host_open_temporary};
    const void* module = entry ? entry(kImageModuleAbi, PDSGEN_VERSION_STRING, &host) : nullptr;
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

void write_image_file(const ImageFile& file, int width, int height, int channels,
                      const float* values, const Provenance& provenance,
                      const std::vector<std::pair<std::string, std::string>>& extra) {
  load_image_writer(file.destination);
  ImageModuleResult result;
  static_cast<const ImageModule*>(loaded().module)
      ->write_image_file(file, width, height, channels, values, provenance, extra, result);
  throw_module_failure(result);
}

DecodedImage decode_image_file(const std::string& path, std::uint64_t max_pixels) {
  const LoadedImageModule& image = loaded();
  if (image.module == nullptr) throw Error(ErrorCode::io, "input", path + ": " + image.error);
  DecodedImage decoded;
  ImageModuleResult result;
  static_cast<const ImageModule*>(image.module)->decode_image(path, max_pixels, decoded, result);
  throw_module_failure(result);
  return decoded;
}

}  // namespace pdsgen::io::detail

namespace pdsgen::io {

void load_image_writer(const std::string& destination) {
  const detail::LoadedImageModule& image = detail::loaded();
  if (image.module == nullptr) {
    throw Error(ErrorCode::io, "output", "cannot write '" + destination + "': " + image.error);
  }
}

}  // namespace pdsgen::io
