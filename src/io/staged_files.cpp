// Temporary files in their destinations' directories, renamed into place on commit (POSIX
// rename(2) is atomic within a directory: readers see the old file or the new one, never a mix).
// Unnamed (O_TMPFILE) where possible, linked under their hidden name just before the rename.
// Every temporary is listed in TemporaryFiles while it exists, so that an interrupt can remove it.
#include "pdsgen/io/staged_files.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <set>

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
// per process and per call; O_EXCL guards against clashes with anything else. The name is cut
// so that the whole stays within NAME_MAX (255 bytes): a legal destination of 236 to 255 bytes
// must not get an illegal temporary.
std::string temporary_name(const std::string& destination) {
  constexpr std::size_t kNameMax = 255;
  const std::size_t slash = destination.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "" : destination.substr(0, slash + 1);
  const std::string file = slash == std::string::npos ? destination : destination.substr(slash + 1);
  static unsigned counter = 0;
  const std::string suffix =
      ".pdsgen-" + std::to_string(getpid()) + "-" + std::to_string(counter++) + ".tmp";
  return dir + "." + file.substr(0, kNameMax - 1 - suffix.size()) + suffix;
}

// Temporaries of runs that were killed outright (SIGKILL, a power cut) stay behind. The first
// time this process stages a file in a directory, it removes those whose process no longer
// exists and that nothing has written for an hour (a process of another PID namespace sharing
// the directory may look dead; the hour keeps its live temporaries).
void remove_stale_temporaries(const std::string& directory) {
  static std::set<std::string> swept;
  if (!swept.insert(directory).second) return;
  DIR* dir = ::opendir(directory.c_str());
  if (!dir) return;
  const std::time_t now = std::time(nullptr);
  while (const dirent* entry = ::readdir(dir)) {
    const std::string name = entry->d_name;
    const std::size_t tag = name.rfind(".pdsgen-");
    if (name[0] != '.' || tag == std::string::npos || name.size() < 4 ||
        name.compare(name.size() - 4, 4, ".tmp") != 0) {
      continue;
    }
    char* end = nullptr;
    const long pid = std::strtol(name.c_str() + tag + 8, &end, 10);
    if (pid <= 0 || *end != '-' || pid == ::getpid()) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours
    struct stat info;
    if (::fstatat(::dirfd(dir), name.c_str(), &info, AT_SYMLINK_NOFOLLOW) != 0 ||
        !S_ISREG(info.st_mode) || now - info.st_mtime < 3600) {
      continue;
    }
    ::unlinkat(::dirfd(dir), name.c_str(), 0);
  }
  ::closedir(dir);
}

// Descriptors left for everything else a run opens (the image module, OpenImageIO's files,
// standard output's duplicate) when unnamed temporaries hold descriptors.
constexpr rlim_t kSpareDescriptors = 64;

// Whether one more unnamed temporary may hold a descriptor while `held_now` do. The first time
// they would not fit, the soft limit is raised to the hard one (pdsgen uses no select()).
bool descriptor_available(std::size_t held_now) {
  rlimit limit;
  if (::getrlimit(RLIMIT_NOFILE, &limit) != 0) return false;
  const auto fits = [&] {
    return limit.rlim_cur == RLIM_INFINITY || held_now + kSpareDescriptors < limit.rlim_cur;
  };
  if (fits()) return true;
  if (limit.rlim_cur == limit.rlim_max) return false;
  limit.rlim_cur = limit.rlim_max;
  return ::setrlimit(RLIMIT_NOFILE, &limit) == 0 && fits();
}

std::string descriptor_path(int fd) {
  return "/proc/self/fd/" + std::to_string(fd);
}

// An unnamed temporary in `directory`, or -1 where the kernel or the file system refuses one.
// Linking it at commit goes through /proc/self/fd (linkat with AT_EMPTY_PATH needs a
// capability), so without /proc there are none.
int open_unnamed(const std::string& directory) {
#ifdef O_TMPFILE
  static const bool proc = ::access("/proc/self/fd", X_OK) == 0;
  if (!proc) return -1;
  int fd;
  do {
    fd = ::open(directory.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0666);
  } while (fd < 0 && errno == EINTR);
  return fd;
#else
  (void)directory;
  return -1;
#endif
}

// Replacing a file keeps its permissions (a 0600 file stays 0600); a symbolic link is replaced
// by a regular file with its target's permissions. Otherwise 0666 filtered by the umask, as a
// plain create would give.
void keep_mode(int fd, const std::string& destination) {
  struct stat existing;
  if (::stat(destination.c_str(), &existing) == 0 && S_ISREG(existing.st_mode)) {
    ::fchmod(fd, existing.st_mode & 07777);
  }
}

}  // namespace

StagedFiles::~StagedFiles() {
  if (committed_) return;
  const TemporaryFiles::Lock held = TemporaryFiles::lock();
  for (const Entry& entry : entries_) discard(held, entry);
}

void StagedFiles::discard(const TemporaryFiles::Lock& held, const Entry& entry) {
  if (entry.fd >= 0) {
    ::close(entry.fd);  // unnamed: it vanishes
  } else {
    std::remove(entry.temporary.c_str());
  }
  TemporaryFiles::forget(held, entry.temporary);
}

// Gives an unnamed temporary its hidden name (a fresh one if a stale file holds it), so that
// rename() can put it in place.
bool StagedFiles::link_unnamed(const TemporaryFiles::Lock& held, Entry& entry) {
  for (unsigned attempt = 0; attempt < 100; ++attempt) {
    if (::linkat(AT_FDCWD, descriptor_path(entry.fd).c_str(), AT_FDCWD, entry.temporary.c_str(),
                 AT_SYMLINK_FOLLOW) == 0) {
      ::close(entry.fd);
      entry.fd = -1;
      TemporaryFiles::add(held, entry.temporary);
      return true;
    }
    if (errno != EEXIST) return false;
    TemporaryFiles::forget(held, entry.temporary);
    entry.temporary = temporary_name(entry.destination);
    TemporaryFiles::add(held, entry.temporary, entry.fd);
  }
  return false;
}

std::string StagedFiles::stage(const std::string& destination) {
  // rename() cannot replace a directory; find out now, before any file is written or renamed.
  struct stat info;
  if (::stat(destination.c_str(), &info) == 0 && S_ISDIR(info.st_mode)) {
    throw Error(ErrorCode::io, "output", "cannot write '" + destination + "': it is a directory");
  }
  const std::string directory = directory_of(destination);
  remove_stale_temporaries(directory);
  {
    // Created and listed under the registry's lock, so an interrupt finds it listed, never
    // misses it (here and below).
    const TemporaryFiles::Lock held = TemporaryFiles::lock();
    if (descriptor_available(TemporaryFiles::unnamed(held))) {
      const int fd = open_unnamed(directory);
      if (fd >= 0) {
        keep_mode(fd, destination);
        const std::string temporary = temporary_name(destination);
        entries_.push_back({temporary, destination, fd});
        TemporaryFiles::add(held, temporary, fd);
        return temporary;
      }
    }
  }
  // A named temporary: any failure of the unnamed one (unsupported, a full disk, no permission)
  // shows here again and is reported.
  for (unsigned attempt = 0; attempt < 100; ++attempt) {
    const std::string temporary = temporary_name(destination);
    const TemporaryFiles::Lock held = TemporaryFiles::lock();
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      keep_mode(fd, destination);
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

// Every output is replaced or none is. Before the first rename, each existing destination gets
// a hard link under a temporary name: a destination that cannot be linked (immutable, a
// directory, a read-only file system) fails the commit before anything is replaced. If a rename
// still fails, the destinations already replaced get their old file back from its link and new
// ones are removed. A file system without hard links commits without that safety net.
void StagedFiles::commit() {
  // Under the registry's lock: an interrupt waits for every rename, or comes before the first.
  const TemporaryFiles::Lock held = TemporaryFiles::lock();
  const auto abandon = [&](std::size_t from, const std::string& message) {
    for (std::size_t j = from; j < entries_.size(); ++j) discard(held, entries_[j]);
    committed_ = true;
    throw Error(ErrorCode::io, "output", message);
  };
  std::vector<std::string> backups(entries_.size());  // empty: nothing to restore
  const auto drop_backups = [&] {
    for (const std::string& backup : backups) {
      if (!backup.empty()) {
        ::unlink(backup.c_str());
        TemporaryFiles::forget(held, backup);
      }
    }
  };
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    const std::string& destination = entries_[i].destination;
    struct stat info;
    if (::lstat(destination.c_str(), &info) != 0) continue;  // a new file: nothing to keep
    const std::string backup = temporary_name(destination);
    if (::link(destination.c_str(), backup.c_str()) == 0) {
      backups[i] = backup;
      TemporaryFiles::add(held, backup);
    } else if (errno != EXDEV && errno != ENOTSUP && errno != EOPNOTSUPP && errno != EMLINK) {
      const std::string reason = std::strerror(errno);
      drop_backups();
      abandon(0, "cannot replace '" + destination + "': " + reason);
    }
  }
  for (std::size_t i = 0; i < entries_.size(); ++i) {
    Entry& entry = entries_[i];
    if ((entry.fd >= 0 && !link_unnamed(held, entry)) ||
        std::rename(entry.temporary.c_str(), entry.destination.c_str()) != 0) {
      const std::string reason = std::strerror(errno);
      for (std::size_t j = 0; j < i; ++j) {
        if (!backups[j].empty()) {
          std::rename(backups[j].c_str(), entries_[j].destination.c_str());
        } else {
          std::remove(entries_[j].destination.c_str());
        }
      }
      drop_backups();
      abandon(i, "cannot replace '" + entry.destination + "': " + reason);
    }
    TemporaryFiles::forget(held, entry.temporary);
  }
  drop_backups();
  TemporaryFiles::count_committed(held, entries_.size());
  committed_ = true;
}

std::vector<std::string> StagedFiles::destinations() const {
  std::vector<std::string> out;
  for (const Entry& entry : entries_) out.push_back(entry.destination);
  return out;
}

}  // namespace pdsgen::io
