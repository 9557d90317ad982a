// The registry of live temporary files (temporary_files.h).
#include "pdsgen/io/temporary_files.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <unordered_set>

namespace pdsgen::io {
namespace {

struct Registry {
  std::mutex mutex;
  std::unordered_set<std::string> paths;  // a volume stages one per slice, thousands
  std::size_t committed = 0;
};

// Never destroyed: the watcher thread may still use it while static destructors run at exit.
Registry& registry() {
  static Registry* const instance = new Registry;
  return *instance;
}

}  // namespace

TemporaryFiles::Lock TemporaryFiles::lock() {
  return Lock(registry().mutex);
}

void TemporaryFiles::add(const Lock&, const std::string& path) {
  registry().paths.insert(path);
}

void TemporaryFiles::forget(const Lock&, const std::string& path) {
  registry().paths.erase(path);
}

bool TemporaryFiles::contains(const Lock&, const std::string& path) {
  return registry().paths.count(path) != 0;
}

void TemporaryFiles::count_committed(const Lock&, std::size_t files) {
  registry().committed += files;
}

TemporaryFiles::Removal TemporaryFiles::remove_all(const Lock&) {
  Removal removal;
  for (const std::string& path : registry().paths) {
    if (::unlink(path.c_str()) == 0) ++removal.removed;
  }
  registry().paths.clear();
  removal.committed = registry().committed;
  return removal;
}

int open_temporary(const std::string& path) {
  const TemporaryFiles::Lock held = TemporaryFiles::lock();
  if (!TemporaryFiles::contains(held, path)) {
    errno = ENOENT;
    return -1;
  }
  int fd;
  do {
    fd = ::open(path.c_str(), O_RDWR | O_TRUNC | O_CLOEXEC);
  } while (fd < 0 && errno == EINTR);
  return fd;
}

}  // namespace pdsgen::io
