// The registry of live temporaries, in process: what the interrupt watcher would remove at each
// stage of StagedFiles' life, and open_temporary() never bringing a removed file back.
#include <fcntl.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "pdsgen/io/staged_files.h"
#include "pdsgen/io/temporary_files.h"

namespace fs = std::filesystem;
using pdsgen::io::StagedFiles;
using pdsgen::io::TemporaryFiles;

namespace {

struct Dir {
  fs::path path;
  Dir() {
    std::string pattern = (fs::temp_directory_path() / "pdsgen-registry-XXXXXX").string();
    REQUIRE(::mkdtemp(pattern.data()) != nullptr);
    path = pattern;
  }
  ~Dir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
  std::size_t entries() const {
    return static_cast<std::size_t>(std::distance(fs::directory_iterator(path), {}));
  }
};

bool listed(const std::string& path) {
  return TemporaryFiles::contains(TemporaryFiles::lock(), path);
}

}  // namespace

TEST_CASE("staged temporaries are listed until they are committed or removed", "[interrupts]") {
  Dir dir;
  std::string first, second;
  {
    StagedFiles staging;
    first = staging.stage((dir.path / "a.csv").string());
    second = staging.stage((dir.path / "b.csv").string());
    CHECK(listed(first));
    CHECK(listed(second));
  }
  // Destroyed without commit: the files are gone and so are the entries.
  CHECK_FALSE(listed(first));
  CHECK_FALSE(listed(second));
  CHECK(dir.entries() == 0);

  // Nothing is listed now, so this removes nothing; it reads the count of committed files.
  const std::size_t before = TemporaryFiles::remove_all(TemporaryFiles::lock()).committed;
  StagedFiles staging;
  const std::string kept = staging.stage((dir.path / "c.csv").string());
  staging.commit();
  CHECK_FALSE(listed(kept));
  CHECK(fs::exists(dir.path / "c.csv"));
  const TemporaryFiles::Removal after = TemporaryFiles::remove_all(TemporaryFiles::lock());
  CHECK(after.removed == 0);
  CHECK(after.committed == before + 1);
}

TEST_CASE("remove_all() removes what an interrupt would find, and nothing comes back",
          "[interrupts]") {
  Dir dir;
  StagedFiles staging;
  const std::string temporary = staging.stage((dir.path / "p.ply").string());
  const int fd = pdsgen::io::open_temporary(temporary);
  REQUIRE(fd >= 0);
  REQUIRE(::write(fd, "partial", 7) == 7);

  const TemporaryFiles::Removal removal = TemporaryFiles::remove_all(TemporaryFiles::lock());
  CHECK(removal.removed == 1);
  CHECK(dir.entries() == 0);
  // A writer still holding the descriptor writes into an unlinked file: harmless.
  CHECK(::write(fd, "more", 4) == 4);
  ::close(fd);
  // A writer that opens the temporary only now must not create it again.
  errno = 0;
  CHECK(pdsgen::io::open_temporary(temporary) == -1);
  CHECK(errno == ENOENT);
  CHECK(dir.entries() == 0);
}
