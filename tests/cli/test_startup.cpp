// Start-up cost of the real pdsgen and pdsanalyze executables: a run that reads and writes no
// image (--version, --help, a summary line, point lists, a usage error) must not load the image
// libraries, so it costs at most 20 ms of CPU and 10 MiB of resident memory; an image run loads
// the image module and writes the image; without the module an image run fails with one line
// and a point-list run still works. The same for pdsanalyze (masks and pictures need the module,
// point lists do not), and where no thread can start (ulimit -u) or the address space is capped
// (ulimit -v).
#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

extern char** environ;

namespace {

namespace fs = std::filesystem;

struct Child {
  int status = -1;
  double cpu_seconds = 0;
  double max_rss_mib = 0;
  std::string err;
};

// Runs `program` with `args` in `dir`, stdout to /dev/null, stderr captured through a file.
Child run(const std::string& program, const std::vector<std::string>& args, const fs::path& dir) {
  const fs::path err_file = dir / "stderr.txt";
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, err_file.c_str(),
                                   O_WRONLY | O_CREAT | O_TRUNC, 0644);
  std::vector<char*> argv{const_cast<char*>(program.c_str())};
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  const fs::path previous = fs::current_path();
  fs::current_path(dir);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, program.c_str(), &actions, nullptr, argv.data(), environ);
  fs::current_path(previous);
  posix_spawn_file_actions_destroy(&actions);
  REQUIRE(spawned == 0);
  Child child;
  struct rusage usage {};
  REQUIRE(wait4(pid, &child.status, 0, &usage) == pid);
  child.cpu_seconds = usage.ru_utime.tv_sec + usage.ru_utime.tv_usec * 1e-6 +
                      usage.ru_stime.tv_sec + usage.ru_stime.tv_usec * 1e-6;
  child.max_rss_mib = usage.ru_maxrss / 1024.0;  // KiB on Linux
  std::ifstream in(err_file);
  std::ostringstream text;
  text << in.rdbuf();
  child.err = text.str();
  return child;
}

int exit_status(const Child& child) {
  return WIFEXITED(child.status) ? WEXITSTATUS(child.status) : -1;
}

struct Scratch {
  fs::path path;
  Scratch() {
    char name[] = "/tmp/pdsgen-startup-XXXXXX";
    REQUIRE(mkdtemp(name) != nullptr);
    path = name;
  }
  ~Scratch() { fs::remove_all(path); }
};

struct Run {
  const char* program;
  std::vector<std::string> args;
  int status = 0;
};

// pdsanalyze's analysis of a point list is work, not start-up (its periodogram alone takes
// longer): the limits below test that it needs no image library.
const std::vector<Run> kRunsWithoutImages{
    {PDSGEN_EXECUTABLE, {"--version"}},
    {PDSGEN_EXECUTABLE, {"--help"}},
    {PDSGEN_EXECUTABLE, {"--tile", "64", "--radius", "4"}},
    {PDSGEN_EXECUTABLE,
     {"--tile", "64", "--radius", "4", "-o", "p.csv", "-o", "p.npy", "-o", "p.ply", "--json"}},
    {PDSGEN_EXECUTABLE, {"--radius", "-1"}, 2},
    {PDSANALYZE_EXECUTABLE, {"--version"}},
    {PDSANALYZE_EXECUTABLE, {"--help"}},
};

}  // namespace

TEST_CASE("a run without images costs at most 20 ms of CPU and 10 MiB", "[startup][cost]") {
  const Scratch dir;
  for (const Run& each : kRunsWithoutImages) {
    // The median of five runs: a shared machine can stall any one of them.
    std::vector<double> cpu, rss;
    int status = -1;
    for (int i = 0; i < 5; ++i) {
      const Child child = run(each.program, each.args, dir.path);
      status = exit_status(child);
      cpu.push_back(child.cpu_seconds);
      rss.push_back(child.max_rss_mib);
    }
    std::sort(cpu.begin(), cpu.end());
    std::sort(rss.begin(), rss.end());
    std::string command = fs::path(each.program).filename();
    for (const std::string& arg : each.args) command += " " + arg;
    INFO(command << ": exit " << status << ", median " << cpu[2] * 1000 << " ms CPU, " << rss[2]
                 << " MiB");
    std::printf("startup: %s: %.1f ms CPU, %.1f MiB\n", command.c_str(), cpu[2] * 1000, rss[2]);
    CHECK(status == each.status);
    CHECK(cpu[2] <= 0.020);
    CHECK(rss[2] <= 10.0);
  }
}

TEST_CASE("an image run loads the image module", "[startup]") {
  const Scratch dir;
  const Child child =
      run(PDSGEN_EXECUTABLE, {"--tile", "64", "--radius", "4", "-o", "m.png"}, dir.path);
  std::printf("startup: pdsgen --tile 64 --radius 4 -o m.png: %.0f ms CPU, %.1f MiB\n",
              child.cpu_seconds * 1000, child.max_rss_mib);
  INFO("status " << child.status << ", stderr: " << child.err);
  CHECK(exit_status(child) == 0);
  CHECK(child.err.empty());
  CHECK(fs::file_size(dir.path / "m.png") > 100);
}

TEST_CASE("without the image module, images fail with one line and point lists work", "[startup]") {
  const Scratch dir;
  // A copy of the executable with no lib/pdsgen/ beside it.
  fs::create_directories(dir.path / "prefix/bin");
  const fs::path copy = dir.path / "prefix/bin/pdsgen";
  fs::copy_file(PDSGEN_EXECUTABLE, copy);
  const Child image = run(copy, {"--tile", "64", "--radius", "4", "-o", "m.png"}, dir.path);
  CHECK(exit_status(image) == 1);
  CHECK(std::count(image.err.begin(), image.err.end(), '\n') == 1);
  CHECK(image.err.find("pdsgen: error: cannot write 'm.png': the image module is missing: no ") ==
        0);
  CHECK(image.err.find("/lib/pdsgen/pdsgen_image.so") != std::string::npos);
  CHECK(!fs::exists(dir.path / "m.png"));
  const Child points = run(copy, {"--tile", "64", "--radius", "4", "-o", "p.csv"}, dir.path);
  CHECK(exit_status(points) == 0);
  CHECK(fs::file_size(dir.path / "p.csv") > 100);
  // A map is read through the module too, whatever the outputs.
  std::ofstream(dir.path / "map.png") << "not read";
  const Child map = run(copy, {"--tile", "64", "--density", "map.png", "-o", "q.csv"}, dir.path);
  CHECK(exit_status(map) == 1);
  CHECK(std::count(map.err.begin(), map.err.end(), '\n') == 1);
  CHECK(map.err.find("pdsgen: error: --density: map.png: the image module is missing: no ") == 0);
  CHECK(!fs::exists(dir.path / "q.csv"));
  fs::remove(dir.path / "map.png");
  // Only temporaries pdsgen made are gone; the directory holds what the runs left.
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir.path)) {
    names.push_back(entry.path().filename());
  }
  std::sort(names.begin(), names.end());
  CHECK(names == std::vector<std::string>{"p.csv", "prefix", "stderr.txt"});
}

namespace {

// A resource limit for run_limited(): RLIMIT_NPROC of 1 (ulimit -u 1) means no thread can start
// for a user that already runs a process, this one; root, whom that limit does not bind, runs
// the child as nobody.
struct Limit {
  int resource = RLIMIT_NPROC;
  rlim_t value = 1;
};

// Runs `program` with `args` under `limit` (fork, setrlimit, exec: posix_spawn sets no limits).
Child run_limited(const std::string& program, const std::vector<std::string>& args,
                  const fs::path& dir, Limit limit) {
  const fs::path err_file = dir / "stderr.txt";
  std::vector<char*> argv{const_cast<char*>(program.c_str())};
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int out = ::open("/dev/null", O_WRONLY);
    const int err = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0666);
    if (out < 0 || err < 0 || ::dup2(out, STDOUT_FILENO) < 0 || ::dup2(err, STDERR_FILENO) < 0 ||
        ::chdir(dir.c_str()) != 0) {
      ::_exit(120);
    }
    if (limit.resource == RLIMIT_NPROC && ::getuid() == 0 &&
        (::setgid(65534) != 0 || ::setuid(65534) != 0)) {
      ::_exit(121);
    }
    const rlimit value{limit.value, limit.value};
    if (::setrlimit(limit.resource, &value) != 0) ::_exit(122);
    ::execv(argv[0], argv.data());
    ::_exit(123);
  }
  Child child;
  REQUIRE(::waitpid(pid, &child.status, 0) == pid);
  std::ifstream in(err_file);
  std::ostringstream text;
  text << in.rdbuf();
  child.err = text.str();
  return child;
}

Child run_without_threads(const std::vector<std::string>& args, const fs::path& dir) {
  return run_limited(PDSGEN_EXECUTABLE, args, dir, Limit{});
}

std::size_t lines(const std::string& text) {
  return static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n'));
}

}  // namespace

// [threads]: not under sanitizers, whose leak check at exit starts a thread of its own.
TEST_CASE("where no thread can start an image run fails with one line and a point list works",
          "[startup][threads]") {
  const Scratch dir;
  fs::permissions(dir.path, fs::perms::all);  // writable by nobody
  const std::string image = (dir.path / "m.png").string(), points = (dir.path / "p.csv").string();
  const Child failed =
      run_without_threads({"--tile", "64", "--radius", "4", "-o", image}, dir.path);
  INFO("stderr: " << failed.err);
  CHECK(exit_status(failed) == 1);
  CHECK(failed.err == "pdsgen: error: cannot write '" + image +
                          "': cannot load the image module: cannot start a thread (Resource "
                          "temporarily unavailable), which OpenImageIO needs (see ulimit -u)\n");
  CHECK(!fs::exists(image));
  // Without its interrupt watcher (it cannot start either), pdsgen runs as before.
  const Child worked =
      run_without_threads({"--tile", "64", "--radius", "4", "-o", points}, dir.path);
  CHECK(exit_status(worked) == 0);
  CHECK(worked.err.empty());
  CHECK(fs::file_size(points) > 100);
}

namespace {

// p.csv and m.png, from one pdsgen run in `dir`.
void write_points_and_mask(const fs::path& dir) {
  REQUIRE(exit_status(run(PDSGEN_EXECUTABLE,
                          {"--tile", "64", "--radius", "4", "-o", "p.csv", "-o", "m.png"}, dir)) ==
          0);
}

}  // namespace

// pdsanalyze reads and writes images through the same module: a point-list run loads no image
// library, and a run that needs one and cannot load it fails with one line.
TEST_CASE("pdsanalyze: without the image module, masks fail with one line and points work",
          "[startup]") {
  const Scratch dir;
  write_points_and_mask(dir.path);
  fs::create_directories(dir.path / "prefix/bin");
  const fs::path copy = dir.path / "prefix/bin/pdsanalyze";
  fs::copy_file(PDSANALYZE_EXECUTABLE, copy);
  const Child points = run(copy, {"p.csv", "--tile", "64", "--json"}, dir.path);
  INFO("stderr: " << points.err);
  CHECK(exit_status(points) == 0);
  CHECK(points.err.empty());
  const Child mask = run(copy, {"m.png", "--mask"}, dir.path);
  INFO("stderr: " << mask.err);
  CHECK(exit_status(mask) == 1);
  CHECK(lines(mask.err) == 1);
  CHECK(mask.err.find("pdsanalyze: m.png: the image module is missing: no ") == 0);
  CHECK(mask.err.find("/lib/pdsgen/pdsgen_image.so") != std::string::npos);
  // A point list's pictures include a PNG: none of them is written.
  const Child plots = run(copy, {"p.csv", "--tile", "64", "--plot", "figures"}, dir.path);
  INFO("stderr: " << plots.err);
  CHECK(exit_status(plots) == 1);
  CHECK(lines(plots.err) == 1);
  CHECK(plots.err.find("the image module is missing") != std::string::npos);
  CHECK((!fs::exists(dir.path / "figures") || fs::is_empty(dir.path / "figures")));
}

TEST_CASE("pdsanalyze: where no thread can start a mask fails with one line and points work",
          "[startup][threads]") {
  const Scratch dir;
  fs::permissions(dir.path, fs::perms::all);  // writable by nobody
  write_points_and_mask(dir.path);
  const std::string mask = (dir.path / "m.png").string();
  const Child failed = run_limited(PDSANALYZE_EXECUTABLE, {mask, "--mask"}, dir.path, Limit{});
  INFO("stderr: " << failed.err);
  CHECK(exit_status(failed) == 1);
  CHECK(failed.err == "pdsanalyze: " + mask +
                          ": cannot load the image module: cannot start a thread (Resource "
                          "temporarily unavailable), which OpenImageIO needs (see ulimit -u)\n");
  const Child worked =
      run_limited(PDSANALYZE_EXECUTABLE, {(dir.path / "p.csv").string(), "--tile", "64", "--json"},
                  dir.path, Limit{});
  INFO("stderr: " << worked.err);
  CHECK(exit_status(worked) == 0);
  CHECK(worked.err.empty());
}

// [limits]: not under sanitizers, whose shadow memory needs terabytes of address space.
TEST_CASE("under ulimit -v runs without images work and image runs fail with one line",
          "[startup][limits]") {
  const Scratch dir;
  write_points_and_mask(dir.path);
  // 64 MiB: far below what OpenImageIO's libraries map. 470 MiB: enough to map them but not to
  // start the threads log4cplus starts while it loads, which aborted or hung the process.
  for (const rlim_t mib : {64, 470}) {
    CAPTURE(mib);
    const Limit limit{RLIMIT_AS, mib << 20};
    const std::string refusal =
        "cannot load the image module: OpenImageIO's libraries need about 512 MiB of address "
        "space, more than the " +
        std::to_string(mib) + " MiB limit leaves (see ulimit -v)\n";
    const Child points = run_limited(
        PDSGEN_EXECUTABLE, {"--tile", "64", "--radius", "4", "-o", "q.csv"}, dir.path, limit);
    INFO("pdsgen points: " << points.err);
    CHECK(exit_status(points) == 0);
    CHECK(points.err.empty());
    const Child image = run_limited(
        PDSGEN_EXECUTABLE, {"--tile", "64", "--radius", "4", "-o", "n.png"}, dir.path, limit);
    INFO("pdsgen image: " << image.err);
    CHECK(exit_status(image) == 1);
    CHECK(image.err == "pdsgen: error: cannot write 'n.png': " + refusal);
    CHECK(!fs::exists(dir.path / "n.png"));
    const Child analysis =
        run_limited(PDSANALYZE_EXECUTABLE, {"p.csv", "--tile", "64", "--json"}, dir.path, limit);
    INFO("pdsanalyze points: " << analysis.err);
    CHECK(exit_status(analysis) == 0);
    CHECK(analysis.err.empty());
    const Child mask = run_limited(PDSANALYZE_EXECUTABLE, {"m.png", "--mask"}, dir.path, limit);
    INFO("pdsanalyze mask: " << mask.err);
    CHECK(exit_status(mask) == 1);
    CHECK(mask.err == "pdsanalyze: m.png: " + refusal);
  }
}
