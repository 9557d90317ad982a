// Failure paths: unwritable destinations, unknown extensions, conflicting options and an
// existing output that must be replaced only on success. Each checks the exit code and that no
// new, partial or temporary file is left behind.
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include "harness.h"
#include "pdsgen/io/staged_files.h"
#include "pdsgen/io/temporary_files.h"

using pdsgen::cli::ExitCode;
using pdsgen::test::exists;
using pdsgen::test::read_file;
using pdsgen::test::run_cli;
using pdsgen::test::TempDir;
using pdsgen::test::write_file;

namespace {
const std::vector<std::string> kPattern{"--tile", "32", "--radius", "2"};

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}
}  // namespace

TEST_CASE("an unwritable directory exits 1 with one error line and no stray files") {
  TempDir dir;
  write_file(dir / "blocker", "a file, not a directory");
  for (const std::string& target :
       {dir / "blocker/out.csv", dir / "missing/out.png", dir / "missing/vol_%d.png"}) {
    INFO(target);
    const bool volume = target.find('%') != std::string::npos;
    const auto result = run_cli(
        with(volume ? std::vector<std::string>{"--tile", "16x16x5", "--radius", "2"} : kPattern,
             {"-o", dir / "good.csv", "-o", target}));
    CHECK(result.exit == ExitCode::failure);
    CHECK(result.out.empty());
    CHECK(pdsgen::test::count_lines(result.err) == 1);
    CHECK(result.err.rfind("pdsgen: error: cannot write '", 0) == 0);
    CHECK(dir.list() == std::vector<std::string>{"blocker"});  // good.csv was not kept either
  }
}

TEST_CASE("a directory without write permission fails (skipped as root)") {
  if (::geteuid() == 0) return;
  TempDir dir;
  const std::string locked = dir / "locked";
  REQUIRE(::mkdir(locked.c_str(), 0555) == 0);
  const auto result = run_cli(with(kPattern, {"-o", locked + "/p.csv"}));
  CHECK(result.exit == ExitCode::failure);
  ::chmod(locked.c_str(), 0755);
  CHECK(dir.list() == std::vector<std::string>{"locked"});
  CHECK_FALSE(exists(locked + "/p.csv"));
}

TEST_CASE("a destination that is a directory fails before anything is replaced") {
  TempDir dir;
  write_file(dir / "p.csv", "old\n");
  REQUIRE(::mkdir((dir / "taken.csv").c_str(), 0755) == 0);
  const auto result = run_cli(with(kPattern, {"-o", dir / "p.csv", "-o", dir / "taken.csv"}));
  CHECK(result.exit == ExitCode::failure);
  CHECK(result.err.find("taken.csv") != std::string::npos);
  CHECK(read_file(dir / "p.csv") == "old\n");
  CHECK(dir.list() == std::vector<std::string>{"p.csv", "taken.csv"});
}

TEST_CASE("usage errors such as unknown extensions or conflicting options write nothing") {
  TempDir dir;
  const std::vector<std::vector<std::string>> cases{
      {"-o", dir / "p.csv", "-o", dir / "p.bmp"},
      {"-o", dir / "p.csv", "--time", "1", "--count", "3"},
      {"-o", dir / "p.csv", "--dim", "2", "--tile", "16x16x8"},
      {"-o", dir / "p.csv", "-o", dir / "m.png", "--type", "float"},
      {"-o", dir / "m.png", "--layout", "atlas"},
      {"-o", dir / "p.csv", "--progress", "--no-progress"},
      {"-o", dir / "p.csv", "--count", "100000"},
  };
  for (const auto& args : cases) {
    INFO(args[2] << " " << args[3]);
    const auto result = run_cli(with(kPattern, args));
    CHECK(result.exit == ExitCode::usage);
    CHECK(dir.list().empty());
  }
}

TEST_CASE("an existing output is replaced only on success") {
  TempDir dir;
  const std::string target = dir / "p.csv";
  write_file(target, "old\n");
  write_file(dir / "blocker", "");

  // A later output fails: the earlier one must not be replaced.
  auto result = run_cli(with(kPattern, {"-o", target, "-o", dir / "blocker/q.csv"}));
  CHECK(result.exit == ExitCode::failure);
  CHECK(read_file(target) == "old\n");
  CHECK(dir.list() == std::vector<std::string>{"blocker", "p.csv"});

  // A usage error: same.
  result = run_cli(with(kPattern, {"-o", target, "--radius", "-2"}));
  CHECK(result.exit == ExitCode::usage);
  CHECK(read_file(target) == "old\n");

  // Success replaces it, with the usual permissions, and leaves no temporary file.
  result = run_cli(with(kPattern, {"-o", target}));
  CHECK(result.exit == ExitCode::success);
  CHECK(read_file(target).rfind("x,y\n", 0) == 0);
  CHECK(dir.list() == std::vector<std::string>{"blocker", "p.csv"});
  struct stat info;
  REQUIRE(::stat(target.c_str(), &info) == 0);
  const mode_t mask = ::umask(0);
  ::umask(mask);
  CHECK((info.st_mode & 0777) == (0666 & ~mask));
}

TEST_CASE("StagedFiles removes its temporary files unless committed") {
  TempDir dir;
  {
    pdsgen::io::StagedFiles staging;
    const std::string temporary = staging.stage(dir / "a.txt");
    // Listed, as a file (or, unnamed, as the name it gets at commit) beside its destination.
    CHECK(pdsgen::io::TemporaryFiles::contains(pdsgen::io::TemporaryFiles::lock(), temporary));
    CHECK(temporary.rfind(dir.path() + "/.a.txt.", 0) == 0);
    CHECK(staging.destinations() == std::vector<std::string>{dir / "a.txt"});
  }
  CHECK(dir.list().empty());
  {
    pdsgen::io::StagedFiles staging;
    const int fd = pdsgen::io::open_temporary(staging.stage(dir / "a.txt"));
    REQUIRE(fd >= 0);
    REQUIRE(::write(fd, "new", 3) == 3);
    ::close(fd);
    staging.commit();
  }
  CHECK(dir.list() == std::vector<std::string>{"a.txt"});
  CHECK(read_file(dir / "a.txt") == "new");
}
