// Interrupted and failing runs of the real executables: pdsgen and pdsanalyze run as
// child processes and get SIGINT or SIGTERM while sampling, rasterizing or writing, a file-size
// limit (a full disk, as the writers see it), or their output directory removed mid-write. Each
// case checks how fast the process ends after the signal, its status, the one line on stderr,
// and that the output directory holds no new, partial or temporary file (an existing output keeps
// its old content).
//
// Deterministic on any machine: each run is told to hold at a point of the phase to interrupt
// (PDSGEN_TEST_HOLD, pdsgen/io/test_hold.h), the test waits until it holds there and only then
// signals, so no machine is fast enough to end the phase first. The latencies are printed (ctest
// -V) for the notes.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

// The bound on the time from the signal to the process's end. The watcher reacts at once (a few
// milliseconds are typical, most of it the kernel tearing down a large address space); a second
// leaves room for a loaded 2-core machine and still means "within a second".
constexpr double kMaxLatency = 1.0;
// How long a test waits for a phase to begin before giving up.
constexpr double kPhaseTimeout = 120.0;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// Names in `dir`, sorted; empty when it does not exist.
std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  std::error_code error;
  for (fs::directory_iterator it(dir, error), end; !error && it != end; it.increment(error)) {
    names.push_back(it->path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

bool is_temporary(const std::string& name) {
  return name.size() > 1 && name[0] == '.' && name.find(".pdsgen-") != std::string::npos;
}

std::size_t temporaries_in(const fs::path& dir) {
  std::size_t n = 0;
  for (const std::string& name : names_in(dir)) n += is_temporary(name);
  return n;
}

// Unnamed temporaries (O_TMPFILE) that process `pid` holds open in `dir`: their descriptors
// read as "DIR/#INODE (deleted)" in /proc/PID/fd.
std::size_t unnamed_temporaries(pid_t pid, const fs::path& dir) {
  const fs::path fds = fs::path("/proc") / std::to_string(pid) / "fd";
  const std::string prefix = dir.string() + "/#";
  std::size_t n = 0;
  for (const std::string& fd : names_in(fds)) {
    std::error_code error;
    const std::string target = fs::read_symlink(fds / fd, error).string();
    n += !error && target.rfind(prefix, 0) == 0;
  }
  return n;
}

// A scratch directory, removed with its content at the end. `out` is where the child writes;
// stdout and stderr go to files beside it, not into it.
struct Scratch {
  fs::path root;
  fs::path out;
  Scratch() {
    std::string pattern = (fs::temp_directory_path() / "pdsgen-interrupt-XXXXXX").string();
    REQUIRE(::mkdtemp(pattern.data()) != nullptr);
    root = pattern;
    out = root / "out";
    fs::create_directory(out);
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(root, ignored);
  }
  Scratch(const Scratch&) = delete;
  Scratch& operator=(const Scratch&) = delete;
};

// Where a child's standard output goes: a file beside the scratch directory (read back with
// out()), or somewhere every write fails.
enum class Stdout {
  file,
  full,         // /dev/full: ENOSPC, as on a full disk
  closed,       // descriptor 1 closed
  broken_pipe,  // a pipe whose reader is gone (EPIPE, or SIGPIPE where it is not ignored)
};

// While alive, children started run until the hold point `point` ("writing@5":
// pdsgen/io/test_hold.h) and stay there; reached() says when one holds.
class HoldAt {
 public:
  HoldAt(const std::string& point, const Scratch& scratch) : marker_(scratch.root / "held") {
    ::setenv("PDSGEN_TEST_HOLD", point.c_str(), 1);
    ::setenv("PDSGEN_TEST_HOLD_FILE", marker_.c_str(), 1);
  }
  ~HoldAt() {
    ::unsetenv("PDSGEN_TEST_HOLD");
    ::unsetenv("PDSGEN_TEST_HOLD_FILE");
  }
  HoldAt(const HoldAt&) = delete;
  HoldAt& operator=(const HoldAt&) = delete;
  std::function<bool()> reached() const {
    return [marker = marker_] { return fs::exists(marker); };
  }
  // Lets a held child go on.
  void release() const { fs::remove(marker_); }

 private:
  fs::path marker_;
};

// A child process running a real executable.
class Child {
 public:
  // `fsize_limit` > 0 runs the child under RLIMIT_FSIZE of that many bytes (ulimit -f).
  Child(const std::vector<std::string>& argv, const Scratch& scratch, rlim_t fsize_limit = 0,
        Stdout stdout_to = Stdout::file)
      : err_path_(scratch.root / "stderr"), out_path_(scratch.root / "stdout") {
    std::vector<char*> args;
    for (const std::string& arg : argv) args.push_back(const_cast<char*>(arg.c_str()));
    args.push_back(nullptr);
    const std::string err = err_path_.string(), out = out_path_.string();
    int pipe_ends[2] = {-1, -1};
    if (stdout_to == Stdout::broken_pipe) {
      REQUIRE(::pipe(pipe_ends) == 0);
      ::close(pipe_ends[0]);
    }
    pid_ = ::fork();
    REQUIRE(pid_ >= 0);
    if (pid_ == 0) {
      // Default dispositions and an empty mask, whatever ctest or a CI shell gave us (a
      // background job of a non-interactive shell starts with SIGINT ignored).
      for (const int signo : {SIGINT, SIGTERM, SIGHUP, SIGXFSZ, SIGPIPE}) ::signal(signo, SIG_DFL);
      sigset_t none;
      sigemptyset(&none);
      ::sigprocmask(SIG_SETMASK, &none, nullptr);
      if (fsize_limit > 0) {
        const rlimit limit{fsize_limit, fsize_limit};
        if (::setrlimit(RLIMIT_FSIZE, &limit) != 0) ::_exit(126);
      }
      const int out_fd = stdout_to == Stdout::broken_pipe ? pipe_ends[1]
                         : stdout_to == Stdout::full
                             ? ::open("/dev/full", O_WRONLY)
                             : ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      const int err_fd = ::open(err.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (out_fd < 0 || err_fd < 0) ::_exit(126);
      ::dup2(out_fd, STDOUT_FILENO);
      ::dup2(err_fd, STDERR_FILENO);
      if (stdout_to == Stdout::closed) ::close(STDOUT_FILENO);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    if (pipe_ends[1] >= 0) ::close(pipe_ends[1]);
  }

  ~Child() {
    if (!reaped_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
  }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  bool running() {
    if (reaped_) return false;
    int status = 0;
    const pid_t got = ::waitpid(pid_, &status, WNOHANG);
    if (got == pid_) {
      reaped_ = true;
      status_ = status;
      ended_ = Clock::now();
    }
    return !reaped_;
  }

  // Polls until `condition` holds (true) or the child ended or `timeout` passed (false).
  bool wait_until(const std::function<bool()>& condition, double timeout = kPhaseTimeout) {
    const Clock::time_point start = Clock::now();
    while (running() && seconds_since(start) < timeout) {
      if (condition()) return true;
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
    return false;
  }

  // Sends `signo` and returns the seconds until the child ended (polled every 0.2 ms). A child
  // that outlives `timeout` is killed and reported as taking forever.
  double signal_and_wait(int signo, double timeout = 20.0) {
    REQUIRE(running());
    const Clock::time_point sent = Clock::now();
    REQUIRE(::kill(pid_, signo) == 0);
    while (running()) {
      if (seconds_since(sent) > timeout) {
        ::kill(pid_, SIGKILL);
        wait();
        return 1e9;
      }
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
    return std::chrono::duration<double>(ended_ - sent).count();
  }

  // Waits for the end; returns the wait status.
  int wait(double timeout = kPhaseTimeout) {
    const Clock::time_point start = Clock::now();
    while (running()) {
      if (seconds_since(start) > timeout) ::kill(pid_, SIGKILL);
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return status_;
  }

  pid_t pid() const { return pid_; }
  int status() const { return status_; }
  std::string err() const { return read_text(err_path_); }
  std::string out() const { return read_text(out_path_); }

 private:
  pid_t pid_ = -1;
  fs::path err_path_, out_path_;
  Clock::time_point ended_;
  bool reaped_ = false;
  int status_ = 0;
};

std::string signal_name(int signo) {
  return signo == SIGINT ? "SIGINT" : signo == SIGTERM ? "SIGTERM" : "SIGHUP";
}

// What stderr shows once any progress line has been erased: the text after the last "\r\033[K".
std::string visible_tail(const std::string& err) {
  const std::size_t erase = err.rfind("\r\033[K");
  return erase == std::string::npos ? err : err.substr(erase + 4);
}

void check_interrupted(Child& child, int signo, double latency, const std::string& program,
                       const std::string& what) {
  std::printf("interrupt latency, %s, %s: %.1f ms\n", what.c_str(), signal_name(signo).c_str(),
              latency * 1000);
  if (PDSGEN_TIME_BOUNDS) CHECK(latency < kMaxLatency);  // not under a sanitizer
  INFO("stderr: " << child.err());
  // Ended by the signal itself, as a shell expects of an interrupted program (status 128 + N).
  CHECK(WIFSIGNALED(child.status()));
  if (WIFSIGNALED(child.status())) CHECK(WTERMSIG(child.status()) == signo);
  const std::string err = child.err();
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  CHECK(visible_tail(err) ==
        program + ": interrupted (" + signal_name(signo) + "); no file written\n");
  CHECK(child.out().empty());
}

std::string pdsgen() {
  return PDSGEN_EXECUTABLE;
}

std::string pdsanalyze() {
  return PDSANALYZE_EXECUTABLE;
}

// Runs `argv` until it holds at `hold`, with the progress line showing `progress`, sends
// `signo`, and checks that pdsgen ended interrupted within a second during `phase`, leaving
// nothing in the output directory.
void interrupt_at(const std::vector<std::string>& argv, const Scratch& scratch,
                  const std::string& hold, const std::string& progress, int signo,
                  const std::string& phase) {
  const HoldAt at(hold, scratch);
  Child child(argv, scratch);
  REQUIRE(child.wait_until(at.reached()));
  CHECK(child.err().find(progress) != std::string::npos);
  const double latency = child.signal_and_wait(signo);
  check_interrupted(child, signo, latency, "pdsgen", phase);
  CHECK(names_in(scratch.out).empty());
}

// The child holds at least `n` temporaries in `dir`, named or unnamed.
std::function<bool()> temporaries_at_least(const Child& child, const fs::path& dir, std::size_t n) {
  const pid_t pid = child.pid();
  return [pid, dir, n] { return temporaries_in(dir) + unnamed_temporaries(pid, dir) >= n; };
}

// A 3D job whose writing phase lasts seconds: 128 EXR slices of 512 x 512.
std::vector<std::string> volume_job(const fs::path& dir) {
  std::vector<std::string> args{pdsgen(), "--tile", "512x512x128", "--radius", "8"};
  args.insert(args.end(), {"-o", (dir / "p.csv").string(), "-o", (dir / "vol_%03d.exr").string()});
  return args;
}

}  // namespace

TEST_CASE("SIGINT and SIGTERM while sampling end pdsgen within a second, leaving nothing",
          "[interrupts]") {
  for (const int signo : {SIGINT, SIGTERM}) {
    DYNAMIC_SECTION(signal_name(signo)) {
      Scratch scratch;
      // Held at the sampler's third progress report, with a progress bar drawn (so the erase
      // before the message is exercised).
      interrupt_at({pdsgen(), "--progress", "--tile", "1024", "--radius", "1", "-o",
                    (scratch.out / "p.csv").string(), "-o", (scratch.out / "p.ply").string()},
                   scratch, "sampling@3", "/1000 sampling", signo, "sampling");
    }
  }
}

TEST_CASE("SIGINT while a threshold mask is built ends pdsgen within a second", "[interrupts]") {
  Scratch scratch;
  interrupt_at({pdsgen(), "--progress", "--tile", "256", "--mask", "threshold", "-o",
                (scratch.out / "t.png").string()},
               scratch, "threshold@3", "/1000 threshold mask", SIGINT, "threshold mask");
}

TEST_CASE("SIGTERM while a big distance image is rasterized ends pdsgen within a second",
          "[interrupts]") {
  Scratch scratch;
  // Held halfway down the image's rows, after sampling ended.
  interrupt_at({pdsgen(), "--progress", "--tile", "1024", "--radius", "16", "--mask", "distance",
                "-o", (scratch.out / "d.exr").string()},
               scratch, "rasterizing@512", "1000/1000 sampling", SIGTERM, "distance rasterization");
}

TEST_CASE("SIGINT while threads sample, rasterize or build a mask ends pdsgen within a second",
          "[interrupts]") {
  Scratch scratch;
  SECTION("distance, 4 threads") {
    interrupt_at({pdsgen(), "--progress", "--threads", "4", "--tile", "1024", "--radius", "16",
                  "--mask", "distance", "-o", (scratch.out / "d.exr").string()},
                 // The calling thread reports its own quarter of the rows: held halfway down it.
                 scratch, "rasterizing@128", "1000/1000 sampling", SIGINT,
                 "distance rasterization, 4 threads");
  }
  SECTION("threshold, 3 threads") {
    interrupt_at({pdsgen(), "--progress", "--threads", "3", "--tile", "256", "--mask", "threshold",
                  "-o", (scratch.out / "t.png").string()},
                 scratch, "threshold@3", "/1000 threshold mask", SIGINT,
                 "threshold mask, 3 threads");
  }
  SECTION("sampling, 2 threads") {
    interrupt_at({pdsgen(), "--progress", "--threads", "2", "--tile", "1024", "--radius", "1", "-o",
                  (scratch.out / "p.csv").string()},
                 scratch, "sampling@3", "/1000 sampling", SIGINT, "sampling, 2 threads");
  }
}

TEST_CASE("a signal while files are written removes the temporaries and keeps the old file",
          "[interrupts]") {
  for (const int signo : {SIGINT, SIGTERM}) {
    DYNAMIC_SECTION(signal_name(signo)) {
      Scratch scratch;
      write_text(scratch.out / "p.csv", "old\n");
      // Held at the fifth report of the writing phase (p.csv, the raster, then one per slice):
      // p.csv and two slices staged, the rest to come.
      const HoldAt at("writing@5", scratch);
      Child child(volume_job(scratch.out), scratch);
      REQUIRE(child.wait_until(at.reached()));
      CHECK(temporaries_in(scratch.out) + unnamed_temporaries(child.pid(), scratch.out) == 3);
      const double latency = child.signal_and_wait(signo);
      check_interrupted(child, signo, latency, "pdsgen", "writing 3D slices");
      CHECK(names_in(scratch.out) == std::vector<std::string>{"p.csv"});
      CHECK(read_text(scratch.out / "p.csv") == "old\n");
    }
  }
}

// A volume written as thousands of small PNG slices: a write phase of seconds with thousands of
// temporaries alive at once.
std::vector<std::string> many_slices_job(const fs::path& dir, int slices) {
  return {pdsgen(), "--tile", "16x16x" + std::to_string(slices), "--radius",
          "2",      "-o",     (dir / "v_%05d.png").string()};
}

TEST_CASE("SIGKILL while thousands of slices are written leaves no file", "[interrupts]") {
  Scratch scratch;
  write_text(scratch.out / "v_00000.png", "old");
  Child child(many_slices_job(scratch.out, 4000), scratch);
  if (!child.wait_until(temporaries_at_least(child, scratch.out, 1000))) {
    FAIL("pdsgen ended before its slices could be killed: " << child.err());
  }
  child.signal_and_wait(SIGKILL);
  REQUIRE(WIFSIGNALED(child.status()));
  // Unnamed temporaries vanish with the process; named ones would stay until a later run.
  CHECK(names_in(scratch.out) == std::vector<std::string>{"v_00000.png"});
  CHECK(read_text(scratch.out / "v_00000.png") == "old");
}

TEST_CASE("SIGTERM with thousands of temporaries ends pdsgen as fast as with a few",
          "[interrupts]") {
  Scratch scratch;
  Child child(many_slices_job(scratch.out, 20000), scratch);
  if (!child.wait_until(temporaries_at_least(child, scratch.out, 5000))) {
    FAIL("pdsgen ended before its slices could be interrupted: " << child.err());
  }
  const double latency = child.signal_and_wait(SIGTERM);
  std::printf("interrupt latency, 5000+ temporaries, SIGTERM: %.1f ms\n", latency * 1000);
#ifndef PDSGEN_SANITIZED
  // The README's promise for a loaded machine (a sanitizer runtime's exit is slower).
  CHECK(latency < 0.5);
#endif
  REQUIRE(WIFSIGNALED(child.status()));
  CHECK(WTERMSIG(child.status()) == SIGTERM);
  CHECK(child.err() == "pdsgen: interrupted (SIGTERM); no file written\n");
  CHECK(names_in(scratch.out).empty());
}

TEST_CASE("a signal while one big image is written leaves no partial image", "[interrupts]") {
  Scratch scratch;
  write_text(scratch.out / "d.exr", "old");
  // Held with the whole image staged and not yet renamed into place.
  const HoldAt at("committing", scratch);
  Child child({pdsgen(), "--tile", "1024", "--radius", "16", "--mask", "distance", "-o",
               (scratch.out / "d.exr").string()},
              scratch);
  REQUIRE(child.wait_until(at.reached()));
  CHECK(temporaries_in(scratch.out) + unnamed_temporaries(child.pid(), scratch.out) == 1);
  const double latency = child.signal_and_wait(SIGINT);
  check_interrupted(child, SIGINT, latency, "pdsgen", "a staged 1024^2 EXR");
  CHECK(names_in(scratch.out) == std::vector<std::string>{"d.exr"});
  CHECK(read_text(scratch.out / "d.exr") == "old");
}

TEST_CASE("a full disk (file-size limit) fails the write: exit 1, one line, nothing left",
          "[interrupts]") {
  struct Case {
    std::string file;
    std::vector<std::string> pattern;
  };
  // One case per writer family: buffered point lists, and OpenImageIO's PNG (which reports
  // success after a failed write unless its writes are checked), EXR and TIFF.
  const std::vector<Case> cases{
      {"p.csv", {"--tile", "512", "--radius", "2"}},
      // --quiet: the float PLY's rounding warning is not what this case is about.
      {"p.ply", {"--tile", "512", "--radius", "2", "--quiet"}},
      {"m.png", {"--tile", "512", "--radius", "4", "--mask", "distance", "--type", "uint16"}},
      {"m.exr", {"--tile", "512", "--radius", "4", "--mask", "distance"}},
      {"m.tif", {"--tile", "512", "--radius", "4", "--mask", "distance"}},
  };
  for (const Case& c : cases) {
    DYNAMIC_SECTION(c.file) {
      Scratch scratch;
      write_text(scratch.out / c.file, "old content\n");
      std::vector<std::string> argv{pdsgen()};
      argv.insert(argv.end(), c.pattern.begin(), c.pattern.end());
      argv.insert(argv.end(), {"-o", (scratch.out / c.file).string()});
      Child child(argv, scratch, 16 * 1024);
      const int status = child.wait();
      INFO("stderr: " << child.err());
      REQUIRE(WIFEXITED(status));
      CHECK(WEXITSTATUS(status) == 1);
      CHECK(child.err() == "pdsgen: error: cannot write '" + (scratch.out / c.file).string() +
                               "': File too large\n");
      CHECK(names_in(scratch.out) == std::vector<std::string>{c.file});
      CHECK(read_text(scratch.out / c.file) == "old content\n");
    }
  }
}

TEST_CASE("the output directory removed while writing: exit 1, one line, nothing left",
          "[interrupts]") {
  Scratch scratch;
  const fs::path dir = scratch.out / "sub";
  fs::create_directory(dir);
  // Held at the fifth report of the writing phase, p.csv and two slices staged; the directory
  // is removed, then the run goes on to the next slice.
  const HoldAt at("writing@5", scratch);
  Child child(volume_job(dir), scratch);
  REQUIRE(child.wait_until(at.reached()));
  CHECK(temporaries_in(dir) + unnamed_temporaries(child.pid(), dir) == 3);
  fs::remove_all(dir);
  at.release();
  const int status = child.wait();
  INFO("stderr: " << child.err());
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 1);
  const std::string err = child.err();
  CHECK(std::count(err.begin(), err.end(), '\n') == 1);
  CHECK(err.rfind("pdsgen: error: cannot write '" + (dir / "vol_002.exr").string() + "'", 0) == 0);
  CHECK(err.find("No such file or directory") != std::string::npos);
  CHECK(names_in(scratch.out).empty());
}

TEST_CASE("pdsanalyze --plot interrupted or out of space leaves no partial picture",
          "[interrupts]") {
  Scratch scratch;
  const fs::path mask = scratch.root / "mask.png";
  {
    Child make({pdsgen(), "--tile", "1024", "--radius", "4", "--mask", "cells", "--type", "uint16",
                "-o", mask.string()},
               scratch);
    REQUIRE(make.wait() == 0);
  }
  const fs::path figures = scratch.out / "figures";
  const std::string levels = "0.1,0.2,0.3,0.4,0.5,0.6,0.7,0.8,0.9";
  const std::vector<std::string> analyze{pdsanalyze(), mask.string(), "--mask",        "--levels",
                                         levels,       "--plot",      figures.string()};

  SECTION("SIGINT during the analysis") {
    const HoldAt at("analysis", scratch);
    Child child(analyze, scratch);
    REQUIRE(child.wait_until(at.reached()));
    const double latency = child.signal_and_wait(SIGINT);
    check_interrupted(child, SIGINT, latency, "pdsanalyze", "pdsanalyze analysis");
    CHECK(names_in(figures).empty());
  }
  SECTION("SIGTERM while the pictures are written") {
    fs::create_directories(figures);
    write_text(figures / "level_0.10_pattern.png", "old");
    // Held before the third picture: two staged.
    const HoldAt at("picture@3", scratch);
    Child child(analyze, scratch);
    REQUIRE(child.wait_until(at.reached()));
    CHECK(temporaries_in(figures) + unnamed_temporaries(child.pid(), figures) == 2);
    const double latency = child.signal_and_wait(SIGTERM);
    // The report went to stdout before the pictures; only stderr is checked here.
    std::printf("interrupt latency, pdsanalyze writing pictures, SIGTERM: %.1f ms\n",
                latency * 1000);
    if (PDSGEN_TIME_BOUNDS) CHECK(latency < kMaxLatency);  // not under a sanitizer
    REQUIRE(WIFSIGNALED(child.status()));
    CHECK(WTERMSIG(child.status()) == SIGTERM);
    CHECK(child.err() == "pdsanalyze: interrupted (SIGTERM); no file written\n");
    CHECK(names_in(figures) == std::vector<std::string>{"level_0.10_pattern.png"});
    CHECK(read_text(figures / "level_0.10_pattern.png") == "old");
  }
  SECTION("a file-size limit") {
    Child child(analyze, scratch, 64 * 1024);
    const int status = child.wait();
    INFO("stderr: " << child.err());
    REQUIRE(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 1);
    const std::string err = child.err();
    CHECK(std::count(err.begin(), err.end(), '\n') == 1);
    CHECK(err.rfind("pdsanalyze: cannot write '" + figures.string() + "/level_", 0) == 0);
    CHECK(err.find("File too large") != std::string::npos);
    CHECK(names_in(figures).empty());
  }
}

TEST_CASE("standard output that refuses writes: exit 1, one line, no file replaced",
          "[interrupts]") {
  Scratch scratch;
  const fs::path points = scratch.root / "p.csv";
  {
    Child make({pdsgen(), "--tile", "64", "--radius", "4", "-o", points.string()}, scratch);
    REQUIRE(make.wait() == 0);
  }
  struct Case {
    std::string name;
    std::vector<std::string> argv;
    std::string prefix;
  };
  const std::string small_job = "--tile=64";
  const std::vector<Case> cases{
      {"summary line", {pdsgen(), small_job, "--radius", "4"}, "pdsgen: error: "},
      {"--json", {pdsgen(), small_job, "--radius", "4", "--json"}, "pdsgen: error: "},
      {"--help", {pdsgen(), "--help"}, "pdsgen: error: "},
      {"--version", {pdsgen(), "--version"}, "pdsgen: error: "},
      // Several blocks of points, and a file beside them that must not be replaced.
      {"-o - csv",
       {pdsgen(), "--tile", "1024", "--radius", "2", "-o", "-", "-o",
        (scratch.out / "p.csv").string()},
       "pdsgen: error: "},
      {"-o - txt", {pdsgen(), small_job, "-o", "-", "--format", "txt"}, "pdsgen: error: "},
      {"-o - json", {pdsgen(), small_job, "-o", "-", "--format", "json"}, "pdsgen: error: "},
      {"pdsanalyze report", {pdsanalyze(), points.string(), "--tile", "64"}, "pdsanalyze: "},
      {"pdsanalyze --json",
       {pdsanalyze(), points.string(), "--tile", "64", "--json"},
       "pdsanalyze: "},
      {"pdsanalyze --help", {pdsanalyze(), "--help"}, "pdsanalyze: "},
  };
  const std::vector<std::pair<Stdout, std::string>> sinks{{Stdout::full, "No space left on device"},
                                                          {Stdout::closed, "Bad file descriptor"},
                                                          {Stdout::broken_pipe, "Broken pipe"}};
  for (const Case& c : cases) {
    for (const auto& [sink, reason] : sinks) {
      DYNAMIC_SECTION(c.name << " to " << reason) {
        write_text(scratch.out / "p.csv", "old\n");
        Child child(c.argv, scratch, 0, sink);
        const int status = child.wait();
        INFO("stderr: " << child.err());
        // Not killed by SIGPIPE: the closed pipe is reported like any write error.
        REQUIRE(WIFEXITED(status));
        CHECK(WEXITSTATUS(status) == 1);
        CHECK(child.err() == c.prefix + "cannot write standard output: " + reason + "\n");
        CHECK(names_in(scratch.out) == std::vector<std::string>{"p.csv"});
        CHECK(read_text(scratch.out / "p.csv") == "old\n");
      }
    }
  }
}

TEST_CASE("point lists on standard output: -o - with --format csv, txt or json", "[interrupts]") {
  Scratch scratch;
  const fs::path file = scratch.out / "p.csv";
  for (const std::string format : {"csv", "txt", "json"}) {
    DYNAMIC_SECTION(format) {
      const std::string name = "p." + format;
      Child to_file(
          {pdsgen(), "--tile", "64", "--radius", "4", "-o", (scratch.out / name).string()},
          scratch);
      REQUIRE(to_file.wait() == 0);
      // The same command apart from -o: the provenance in the json differs only there.
      Child streamed({pdsgen(), "--tile", "64", "--radius", "4", "-o", "-", "--format", format},
                     scratch);
      REQUIRE(streamed.wait() == 0);
      CHECK(streamed.err().empty());
      std::string expected = read_text(scratch.out / name);
      if (format == "json") {
        const std::string from = "-o " + (scratch.out / name).string();
        const std::size_t at = expected.find(from);
        REQUIRE(at != std::string::npos);
        expected.replace(at, from.size(), "-o - --format json");
      }
      CHECK(streamed.out() == expected);
    }
  }
}
