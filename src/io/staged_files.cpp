// Temporary files beside their destinations, renamed into place on commit (POSIX rename(2) is
// atomic within a directory: readers see the old file or the new one, never a mix). Every
// temporary is listed in TemporaryFiles while it exists, so that an interrupt can remove it.
#include "pdsgen/io/staged_files.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>

#include "pdsgen/error.h"
#include "pdsgen/io/temporary_files.h"

namespace pdsgen::io {
namespace {

std::string directory_of(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// ".name.pdsgen-<pid>-<n>.tmp" in the destination's directory: hidden, recognisable, and unique
// per process and per call; O_EXCL guards against clashes with anything else.
std::string temporary_name(const std::string& destination) {
  const std::size_t slash = destination.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : destination.substr(0, slash + 1);
  const std::string file = slash == std::string::npos ? destination : destination.substr(slash + 1);
  static unsigned counter = 0;
  return dir + "." + file + ".pdsgen-" + std::to_string(getpid()) + "-" +
         std::to_string(counter++) + ".tmp";
}

}  // namespace

StagedFiles::~StagedFiles() {
  if (committed_) return;
  const TemporaryFiles::Lock held = TemporaryFiles::lock();
  for (const Entry& entry : entries_) {
    std::remove(entry.temporary.c_str());
    TemporaryFiles::forget(held, entry.temporary);
  }
}

std::string StagedFiles::stage(const std::string& destination) {
  // rename() cannot replace a directory; find out now, before any file is written or renamed.
  struct stat info;
  if (::stat(destination.c_str(), &info) == 0 && S_ISDIR(info.st_mode)) {
    throw Error(ErrorCode::io, "output", "cannot write '" + destination + "': it is a directory");
  }
  for (unsigned attempt = 0; attempt < 100; ++attempt) {
    const std::string temporary = temporary_name(destination);
    // Created and listed under the registry's lock, so an interrupt removes it or finds it
    // listed, never misses it. Mode 0666 filtered by the umask: the final file gets the
    // permissions a plain create would.
    const TemporaryFiles::Lock held = TemporaryFiles::lock();
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      entries_.push_back({temporary, destination});
      TemporaryFiles::add(held, temporary);
      return temporary;
    }
    if (errno != EEXIST) {
      throw Error(ErrorCode::io, "output",
                  "cannot write '" + destination + "': cannot create a file in '" +
                      directory_of(destination) + "': " + std::strerror(errno));
    }
  }
  throw Error(ErrorCode::io, "output",
              "cannot find a free temporary name for '" + destination + "'");
}

void StagedFiles::commit() {
  // Under the registry's lock: an interrupt waits for every rename, or comes before the first.
  const TemporaryFiles::Lock held = TemporaryFiles::lock();
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const Entry& entry = entries_[i];
    if (std::rename(entry.temporary.c_str(), entry.destination.c_str()) != 0) {
      const std::string reason = std::strerror(errno);
      for (std::size_t j = i; j < entries_.size(); ++j) {
        std::remove(entries_[j].temporary.c_str());
        TemporaryFiles::forget(held, entries_[j].temporary);
      }
      TemporaryFiles::count_committed(held, i);
      committed_ = true;
      throw Error(ErrorCode::io, "output", "cannot replace '" + entry.destination + "': " + reason);
    }
    TemporaryFiles::forget(held, entry.temporary);
  }
  TemporaryFiles::count_committed(held, entries_.size());
  committed_ = true;
}

std::vector<std::string> StagedFiles::destinations() const {
  std::vector<std::string> out;
  for (const Entry& entry : entries_) out.push_back(entry.destination);
  return out;
}

}  // namespace pdsgen::io
