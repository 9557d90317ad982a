// Atomic output: every file is first written as a temporary in its destination's directory (same
// file system, so the final rename cannot cross file systems) and renamed into place only when
// all outputs of the run have been written. On failure, or when the object is destroyed without
// commit(), the temporary files are removed: no new, partial or half-replaced file is left, and
// an existing destination keeps its old content.
//
// Where the file system allows (Linux O_TMPFILE: ext4, xfs, btrfs, tmpfs...), a temporary has no
// name until the commit links it beside its destination and renames it into place, so a run
// killed outright (SIGKILL, a power cut) leaves nothing behind. Each such temporary holds a
// descriptor until the commit: when descriptors run short (the soft RLIMIT_NOFILE is raised up
// to the hard one first), or where O_TMPFILE is refused, temporaries are hidden named files
// ".NAME.pdsgen-PID-N.tmp", which the next run in that directory removes once they are stale.
#pragma once

#include <string>
#include <vector>

#include "pdsgen/io/temporary_files.h"

namespace pdsgen::io {

class StagedFiles {
 public:
  StagedFiles() = default;
  StagedFiles(const StagedFiles&) = delete;
  StagedFiles& operator=(const StagedFiles&) = delete;
  ~StagedFiles();

  // Creates an empty temporary file for `destination` and returns its name, for the caller to
  // write through open_temporary() (temporary_files.h): an unnamed temporary has no file of that
  // name until the commit. Throws pdsgen::Error(io) when the directory does not accept new files.
  std::string stage(const std::string& destination);

  // Renames every staged file onto its destination, in staging order. Throws pdsgen::Error(io)
  // if a rename fails; the files not yet renamed are then removed.
  void commit();

  // Destinations, in staging order.
  std::vector<std::string> destinations() const;

 private:
  struct Entry {
    std::string temporary;  // its name (for an unnamed one, the name it gets at commit)
    std::string destination;
    int fd = -1;  // an unnamed temporary's descriptor until it is linked; -1 once named
  };
  static void discard(const TemporaryFiles::Lock& held, const Entry& entry);
  static bool link_unnamed(const TemporaryFiles::Lock& held, Entry& entry);
  std::vector<Entry> entries_;
  bool committed_ = false;
};

}  // namespace pdsgen::io
