// Standard output as a checked destination: the summary line, --json, --help, pdsanalyze's report
// and `-o -` point lists. A write that does not reach stdout (a closed pipe, a full disk, a
// closed descriptor) is a pdsgen::Error(io) like any failed file write, not a silent success.
#pragma once

#include <iosfwd>
#include <string_view>

namespace pdsgen::io {

// Call first in main(). Makes a closed descriptor 0, 1 or 2 a placeholder on /dev/null opened
// the wrong way round, so reads and writes on it fail (EBADF) and no file the run opens can take
// its number (a temporary opened as descriptor 1 would receive the summary line). Ignores
// SIGPIPE: writing to a pipe whose reader has gone fails with EPIPE, reported and cleaned up
// like any other write error, instead of killing the process with its temporaries.
void prepare_standard_streams();

// Writes `text` to descriptor 1 in full. Throws pdsgen::Error(io, field "output"):
// "cannot write standard output: REASON".
void write_standard_output(std::string_view text);

// The end of main(): writes `text` (what the run printed for standard output) and returns
// `status`; when standard output refuses it, prints "PREFIXcannot write standard output: REASON"
// on `err` and returns 1 (a failure, whatever `status` was).
int finish_standard_output(std::string_view text, int status, std::ostream& err,
                           std::string_view prefix);

}  // namespace pdsgen::io
