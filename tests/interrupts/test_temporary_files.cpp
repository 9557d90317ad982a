// The registry of live temporaries, in process: what the interrupt watcher would remove at each
// stage of StagedFiles' life, and open_temporary() never bringing a removed file back.
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <cerrno>
#include <chrono>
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

namespace {

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Stages `destination` and writes `text` into its temporary as pdsgen's writers do, through
// open_temporary() (an unnamed temporary has no path to open).
void write_staged(StagedFiles& staging, const fs::path& destination, const std::string& text) {
  const int fd = pdsgen::io::open_temporary(staging.stage(destination.string()));
  REQUIRE(fd >= 0);
  REQUIRE(::write(fd, text.data(), text.size()) == static_cast<ssize_t>(text.size()));
  ::close(fd);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST_CASE("a commit that fails part-way replaces no output", "[interrupts]") {
  Dir dir;
  const fs::path a = dir.path / "a.csv", sub = dir.path / "sub", z = sub / "z.png";
  fs::create_directory(sub);
  write_text(a, "old a\n");
  const auto stage_both = [&](StagedFiles& staging) {
    write_staged(staging, a, "new a\n");
    write_staged(staging, z, "new z\n");
  };
  SECTION("a destination that cannot be replaced is found before the first rename") {
    StagedFiles staging;
    stage_both(staging);
    fs::create_directory(z);  // after stage()'s own check: rename() onto it must fail
    CHECK_THROWS_WITH(staging.commit(), Catch::Contains("cannot replace '" + z.string() + "'"));
    CHECK(read_text(a) == "old a\n");
  }
  SECTION("a rename that fails after the first restores what was replaced") {
    StagedFiles staging;
    write_staged(staging, a, "new a\n");
    write_staged(staging, (dir.path / "new.csv"), "new\n");
    write_staged(staging, z, "new z\n");
    fs::remove_all(sub);  // z.png's temporary and directory gone: its rename fails (ENOENT)
    CHECK_THROWS_WITH(staging.commit(), Catch::Contains("No such file or directory"));
    CHECK(read_text(a) == "old a\n");
    CHECK_FALSE(fs::exists(dir.path / "new.csv"));
  }
  // Nothing left behind: no temporary, no backup link.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir.path)) {
    names.push_back(entry.path().filename().string());
  }
  for (const std::string& name : names) CHECK(name.find(".pdsgen-") == std::string::npos);
  CHECK(TemporaryFiles::remove_all(TemporaryFiles::lock()).removed == 0);
}

TEST_CASE("replacing an output keeps its mode; names up to NAME_MAX get a temporary",
          "[interrupts]") {
  Dir dir;
  const fs::path kept = dir.path / "private.csv";
  write_text(kept, "old\n");
  fs::permissions(kept, fs::perms::owner_read | fs::perms::owner_write);
  // 255 bytes: the longest legal name (its temporary used to pass NAME_MAX and fail).
  const fs::path longest = dir.path / (std::string(251, 'n') + ".csv");
  {
    StagedFiles staging;
    write_staged(staging, kept, "new\n");
    write_staged(staging, longest, "long\n");
    staging.commit();
  }
  CHECK(read_text(kept) == "new\n");
  CHECK(fs::status(kept).permissions() == (fs::perms::owner_read | fs::perms::owner_write));
  CHECK(read_text(longest) == "long\n");
  CHECK(dir.entries() == 2);
}

TEST_CASE("temporaries of killed runs are removed once they are an hour old", "[interrupts]") {
  Dir dir;
  // A process that has ended: its id names no process now.
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) ::_exit(0);
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  const std::string dead = std::to_string(child), alive = std::to_string(::getpid());
  const fs::path stale = dir.path / (".a.csv.pdsgen-" + dead + "-0.tmp");
  const fs::path recent = dir.path / (".b.csv.pdsgen-" + dead + "-1.tmp");
  const fs::path live = dir.path / (".c.csv.pdsgen-" + alive + "-9999.tmp");
  for (const fs::path& path : {stale, recent, live}) write_text(path, "partial");
  const auto two_hours_ago = fs::file_time_type::clock::now() - std::chrono::hours(2);
  fs::last_write_time(stale, two_hours_ago);
  fs::last_write_time(live, two_hours_ago);
  {
    StagedFiles staging;
    write_staged(staging, (dir.path / "out.csv"), "new\n");
    staging.commit();
  }
  CHECK_FALSE(fs::exists(stale));
  CHECK(fs::exists(recent));  // its process may be alive in another PID namespace
  CHECK(fs::exists(live));    // this process's own
}

namespace {

// Whether `dir` takes unnamed files (O_TMPFILE), asked directly.
bool unnamed_files_work(const fs::path& dir) {
  const int fd = ::open(dir.c_str(), O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
  if (fd < 0) return false;
  ::close(fd);
  return true;
}

std::size_t unnamed_listed() {
  return TemporaryFiles::unnamed(TemporaryFiles::lock());
}

}  // namespace

TEST_CASE("temporaries have no name until the commit, where the file system allows",
          "[interrupts]") {
  Dir dir;
  const bool unnamed = unnamed_files_work(dir.path);
  if (!unnamed) WARN("no O_TMPFILE in " << dir.path << ": the named temporaries are tested");
  {
    StagedFiles staging;
    for (int i = 0; i < 3; ++i) {
      write_staged(staging, dir.path / ("s" + std::to_string(i) + ".csv"), std::to_string(i));
    }
    // Nothing in the directory that a SIGKILL now would leave behind.
    CHECK(unnamed_listed() == (unnamed ? 3u : 0u));
    CHECK(dir.entries() == (unnamed ? 0u : 3u));
    staging.commit();
    CHECK(unnamed_listed() == 0);
  }
  CHECK(dir.entries() == 3);
  for (int i = 0; i < 3; ++i) {
    CHECK(read_text(dir.path / ("s" + std::to_string(i) + ".csv")) == std::to_string(i));
  }
  // Staged, then dropped: the unnamed files vanish without a trace.
  {
    StagedFiles staging;
    write_staged(staging, dir.path / "gone.csv", "gone");
  }
  CHECK(dir.entries() == 3);
  CHECK(unnamed_listed() == 0);
}

TEST_CASE("when descriptors run short, the remaining temporaries are named", "[interrupts]") {
  Dir dir;
  if (!unnamed_files_work(dir.path)) {
    WARN("no O_TMPFILE in " << dir.path << ": nothing to test");
    return;
  }
  // In a child: the descriptor limit (hard and soft: not raised) stays there.
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    const rlimit limit{128, 128};
    if (::setrlimit(RLIMIT_NOFILE, &limit) != 0) ::_exit(10);
    constexpr int kFiles = 200;
    {
      StagedFiles staging;
      for (int i = 0; i < kFiles; ++i) {
        const std::string name = (dir.path / ("f" + std::to_string(i))).string();
        const int fd = pdsgen::io::open_temporary(staging.stage(name));
        if (fd < 0 || ::write(fd, name.data(), name.size()) != static_cast<ssize_t>(name.size())) {
          ::_exit(11);
        }
        ::close(fd);
      }
      // 64 descriptors stay free for the rest of the process: some unnamed, the rest named.
      const std::size_t unnamed = unnamed_listed();
      if (unnamed == 0 || unnamed > 128 - 64) ::_exit(12);
      if (dir.entries() != kFiles - unnamed) ::_exit(13);
      staging.commit();
    }
    if (dir.entries() != kFiles) ::_exit(14);
    for (int i = 0; i < kFiles; ++i) {
      const std::string name = (dir.path / ("f" + std::to_string(i))).string();
      if (read_text(name) != name) ::_exit(15);
    }
    ::_exit(0);
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
}
