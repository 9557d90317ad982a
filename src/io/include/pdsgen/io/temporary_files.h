// The process-wide list of temporary files that exist right now: created by StagedFiles::stage()
// and not yet renamed into place or removed. An interrupt watcher (src/cli/interrupt.h) removes
// them all before the process ends on SIGINT or SIGTERM, so an interrupted run leaves no
// temporary, partial or half-replaced file.
//
// A temporary is named (a hidden file beside its destination) or unnamed: a file opened with
// O_TMPFILE that has no name until the commit links it, listed with its descriptor under the
// name it will get. An unnamed one needs no removal: it vanishes with the process, even on
// SIGKILL or a power cut.
//
// One mutex guards the list and every step that must not interleave with that removal:
// - creating a temporary and adding it (stage()), so none is created unseen;
// - opening a temporary for writing (open_temporary()), which never creates it again, so a late
//   open cannot bring back a file the watcher removed;
// - renaming staged files into place (StagedFiles::commit()), so a commit is atomic with
//   respect to interruption: all the renames happen, or none.
// The watcher takes the mutex, removes the files and ends the process while still holding it.
// The functions that need the mutex take the lock as an argument, so a caller cannot forget it.
// Not for signal handlers (the mutex and the list allocate); the watcher is an ordinary thread.
#pragma once

#include <cstddef>
#include <mutex>
#include <string>

namespace pdsgen::io {

class TemporaryFiles {
 public:
  using Lock = std::unique_lock<std::mutex>;

  // Takes the registry's mutex (blocks while another thread holds it).
  static Lock lock();

  // Lists `path`: a named file (fd -1), or the name an unnamed file opened as `fd` will get
  // (the caller keeps and closes the descriptor). Listing a path again replaces its descriptor.
  static void add(const Lock& held, const std::string& path, int fd = -1);
  // Forgets `path` after it was renamed or removed; no effect when it is not listed.
  static void forget(const Lock& held, const std::string& path);
  static bool contains(const Lock& held, const std::string& path);
  // Unnamed temporaries listed now (each holds a descriptor).
  static std::size_t unnamed(const Lock& held);
  // Counts files renamed into place, so an interruption after a commit can say so.
  static void count_committed(const Lock& held, std::size_t files);

  struct Removal {
    std::size_t removed = 0;    // temporaries unlinked now, or unnamed ones left to vanish
    std::size_t committed = 0;  // files renamed into place earlier in this process
  };
  // Unlinks every listed named file (best effort: one already gone is not an error) and empties
  // the list; unnamed ones are left open, to vanish when the process ends.
  static Removal remove_all(const Lock& held);
};

// Opens a listed temporary for reading and writing, truncated, without O_CREAT (an unnamed one:
// a duplicate of its descriptor, at offset 0): returns a file descriptor (O_CLOEXEC; the caller
// closes it), or -1 with errno set (ENOENT when `path` is not listed, for instance because an
// interrupt removed it, or because its directory was removed). Holds the mutex only while
// opening.
int open_temporary(const std::string& path);

}  // namespace pdsgen::io
