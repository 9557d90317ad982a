// The registry of live temporary files (temporary_files.h).
#include "pdsgen/io/temporary_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <unordered_map>

namespace pdsgen::io {
namespace {

struct Registry {
  std::mutex mutex;
  // Path -> descriptor of an unnamed temporary, or -1. A volume stages one per slice, thousands.
  std::unordered_map<std::string, int> paths;
  std::size_t unnamed = 0;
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

void TemporaryFiles::add(const Lock& held, const std::string& path, int fd) {
  forget(held, path);
  registry().paths.emplace(path, fd);
  if (fd >= 0) ++registry().unnamed;
}

void TemporaryFiles::forget(const Lock&, const std::string& path) {
  const auto found = registry().paths.find(path);
  if (found == registry().paths.end()) return;
  if (found->second >= 0) --registry().unnamed;
  registry().paths.erase(found);
}

bool TemporaryFiles::contains(const Lock&, const std::string& path) {
  return registry().paths.count(path) != 0;
}

std::size_t TemporaryFiles::unnamed(const Lock&) {
  return registry().unnamed;
}

void TemporaryFiles::count_committed(const Lock&, std::size_t files) {
  registry().committed += files;
}

TemporaryFiles::Removal TemporaryFiles::remove_all(const Lock&) {
  Removal removal;
  for (const auto& [path, fd] : registry().paths) {
    if (fd >= 0 || ::unlink(path.c_str()) == 0) ++removal.removed;
  }
  registry().paths.clear();
  registry().unnamed = 0;
  removal.committed = registry().committed;
  return removal;
}

// Truncates only a temporary that holds bytes (one opened a second time): truncating an empty
// file is not free on ext4, whose later unlink (or final close) then takes milliseconds, and an
// interrupt removes thousands of temporaries at once.
int open_temporary(const std::string& path) {
  const TemporaryFiles::Lock held = TemporaryFiles::lock();
  const auto found = registry().paths.find(path);
  if (found == registry().paths.end()) {
    errno = ENOENT;
    return -1;
  }
  int fd;
  if (found->second >= 0) {
    // The duplicate shares the unnamed file's offset: rewound below.
    fd = ::fcntl(found->second, F_DUPFD_CLOEXEC, 0);
  } else {
    do {
      fd = ::open(path.c_str(), O_RDWR | O_CLOEXEC);
    } while (fd < 0 && errno == EINTR);
  }
  if (fd < 0) return -1;
  struct stat info;
  if (::fstat(fd, &info) != 0 || (info.st_size > 0 && ::ftruncate(fd, 0) != 0) ||
      ::lseek(fd, 0, SEEK_SET) != 0) {
    const int saved = errno;
    ::close(fd);
    errno = saved;
    return -1;
  }
  return fd;
}

}  // namespace pdsgen::io
