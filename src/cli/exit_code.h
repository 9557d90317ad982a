// pdsgen's exit status, documented once here and repeated in --help and man/pdsgen.1.
#pragma once

namespace pdsgen::cli {

enum class ExitCode {
  success = 0,  // every requested file was written (or the summary printed)
  failure = 1,  // a runtime or I/O failure, e.g. an unwritable output; no new file is left
  usage = 2,    // bad arguments or an impossible request; nothing was sampled or written
};

// The same text for the --help epilogue and the tests.
inline constexpr const char* kExitStatusHelp =
    "Exit status: 0 success, 1 runtime or I/O failure (no new file is left), 2 usage error. "
    "SIGINT, SIGTERM and SIGHUP end pdsgen at once, killed by the signal (no new file is left).";

}  // namespace pdsgen::cli
