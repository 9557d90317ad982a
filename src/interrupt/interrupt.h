// Interrupted runs leave no files behind: SIGINT, SIGTERM and SIGHUP are handled by one watcher
// thread that removes every live temporary (pdsgen/io/temporary_files.h), prints one line and
// ends the process as the signal would have, so the parent sees "killed by SIGINT" (a shell
// reports status 128 + N: 130 for SIGINT, 143 for SIGTERM, 129 for SIGHUP).
//
// Why a thread and not a signal handler: removing files needs the registry's mutex and its
// list, which a handler may not touch, and the watcher reacts at once, whatever the main thread
// is doing (sampling, rasterizing, inside OpenImageIO), with no polling in the hot loops. A
// commit in progress finishes first (it holds the registry's mutex), so an interruption leaves
// either the old files or all the new ones.
//
// Also ignores SIGXFSZ: a file-size limit (ulimit -f) then fails the write with EFBIG, which the
// writers report ("cannot write 'FILE': File too large", exit 1) and clean up after, instead of
// killing the process with its temporaries left behind.
//
// A signal that comes before main() (while the dynamic loader maps OpenImageIO's libraries, up to
// a second on a loaded machine) still ends the process at once without a message; nothing has
// been written then. Used by pdsgen's and pdsanalyze's main() only; in-process tests run
// without it.
#pragma once

namespace pdsgen::cli {

// Call first in main(), before anything can start a thread (OpenImageIO does): the signals are
// blocked in the calling thread, every later thread inherits that mask, and only the watcher
// waits for them. `program` prefixes the message ("pdsgen: interrupted (SIGINT); no file
// written"). Calling it twice has no further effect.
void watch_interrupts(const char* program);

// Progress lines say whether a redrawn line is on stderr now, so the watcher can erase it
// before its message; and once interrupted, progress stops drawing (the process is ending).
void note_progress_line(bool drawn);
bool interrupted();

}  // namespace pdsgen::cli
