// The interrupt watcher (interrupt.h).
#include "interrupt.h"

#include <pthread.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <string>
#include <thread>

#include "pdsgen/io/temporary_files.h"

namespace pdsgen::cli {
namespace {

std::atomic<bool> g_line_drawn{false};
std::atomic<bool> g_interrupted{false};
pthread_t g_watcher;  // set before the handler below is installed

constexpr int kWatched[] = {SIGINT, SIGTERM, SIGHUP};

const char* signal_name(int signo) {
  switch (signo) {
    case SIGINT:
      return "SIGINT";
    case SIGTERM:
      return "SIGTERM";
    default:
      return "SIGHUP";
  }
}

void write_all(const std::string& text) {
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(STDERR_FILENO, text.data() + done, text.size() - done);
    if (n <= 0) return;  // stderr closed or broken: nothing more to do about it
    done += static_cast<std::size_t>(n);
  }
}

// Belt and braces: every thread pdsgen starts blocks the signals, but a thread that a library
// started before main() (or one that unblocks signals itself) could receive one; instead of
// the default action killing the process there, with the temporaries left, it is passed on to
// the watcher. pthread_kill() is async-signal-safe.
extern "C" void forward_to_watcher(int signo) {
  const int saved = errno;
  pthread_kill(g_watcher, signo);
  errno = saved;
}

[[noreturn]] void watch(std::string program, sigset_t set) {
  // Named so that tests and debuggers can tell it is up (/proc/PID/task/*/comm).
  pthread_setname_np(pthread_self(), "pdsgen-signals");
  int signo = 0;
  while (sigwait(&set, &signo) != 0) {
  }
  g_interrupted = true;
  // Held until the process ends: no temporary can be created, opened or renamed after this.
  const io::TemporaryFiles::Lock held = io::TemporaryFiles::lock();
  const io::TemporaryFiles::Removal removal = io::TemporaryFiles::remove_all(held);
  std::string message = g_line_drawn ? "\r\033[K" : "";
  message += program + ": interrupted (" + signal_name(signo) + ")";
  // After a commit the new files are complete and in place; say so rather than "no file".
  message += removal.committed > 0 && removal.removed == 0 ? " after its files were written\n"
                                                           : "; no file written\n";
  write_all(message);
  // End as the signal would: default action, unblocked in this thread only, raised here.
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = SIG_DFL;
  sigemptyset(&action.sa_mask);
  sigaction(signo, &action, nullptr);
  sigset_t just_this;
  sigemptyset(&just_this);
  sigaddset(&just_this, signo);
  pthread_sigmask(SIG_UNBLOCK, &just_this, nullptr);
  raise(signo);
  _exit(128 + signo);  // not reached: the default action of these signals ends the process
}

}  // namespace

void watch_interrupts(const char* program) {
  static std::atomic<bool> started{false};
  if (started.exchange(true)) return;
  std::signal(SIGXFSZ, SIG_IGN);
  // A signal ignored when we started (nohup, a background job of a non-interactive shell)
  // stays ignored: whoever started us asked for that.
  sigset_t waited;
  sigemptyset(&waited);
  for (const int signo : kWatched) {
    struct sigaction current;
    if (sigaction(signo, nullptr, &current) == 0 && current.sa_handler != SIG_IGN) {
      sigaddset(&waited, signo);
    }
  }
  if (sigisemptyset(&waited)) return;
  pthread_sigmask(SIG_BLOCK, &waited, nullptr);
  try {
    std::thread watcher(watch, std::string(program), waited);
    g_watcher = watcher.native_handle();
    watcher.detach();
  } catch (const std::exception&) {
    // No thread (resource limits): the signals keep their default action, as before.
    pthread_sigmask(SIG_UNBLOCK, &waited, nullptr);
    return;
  }
  struct sigaction forward;
  std::memset(&forward, 0, sizeof forward);
  forward.sa_handler = forward_to_watcher;
  forward.sa_flags = SA_RESTART;
  sigfillset(&forward.sa_mask);
  for (const int signo : kWatched) {
    if (sigismember(&waited, signo)) sigaction(signo, &forward, nullptr);
  }
}

void note_progress_line(bool drawn) {
  g_line_drawn = drawn;
}

bool interrupted() {
  return g_interrupted;
}

}  // namespace pdsgen::cli
