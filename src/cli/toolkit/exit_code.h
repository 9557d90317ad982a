// The exit status of pdsgen and pdsanalyze, documented in each one's --help and man page.
#pragma once

#include "pdsgen/error.h"

namespace pdsgen::cli {

enum class ExitCode {
  success = 0,  // the requested files were written (or the report printed)
  failure = 1,  // a runtime or I/O failure, e.g. an unreadable input or an unwritable output
  usage = 2,    // bad arguments or an impossible request; nothing was written
};

// invalid_argument, unsatisfiable and resource_limit are usage problems (2); io and cancelled
// are failures (1).
ExitCode exit_code_for(ErrorCode code);

}  // namespace pdsgen::cli
