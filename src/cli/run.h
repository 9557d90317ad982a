// Executing parsed options: sample, write every output atomically, report.
#pragma once

#include <iosfwd>
#include <string>

#include "exit_code.h"
#include "options.h"

namespace pdsgen::cli {

// Where run() talks: stdout for results, stderr for warnings, progress and errors.
struct Console {
  std::ostream& out;
  std::ostream& err;
  bool err_is_terminal = false;  // decides whether progress is shown by default
};

// Samples the pattern and writes every output (all or none: see io::StagedFiles). Never throws;
// problems are reported on console.err as one line and turned into the exit code.
ExitCode run(const Options& options, Console& console);

// What run() warns about before it starts, one line each (empty under --quiet): dots that can
// share a pixel (a radius < sqrt(2): `smallest_radius`, that of the map, or --radius when 0),
// and an image type that cannot keep every rank of a threshold mask distinct (half from 2048
// pixels, float from 4096 x 4096).
std::string warnings(const Options& options, double smallest_radius = 0);

}  // namespace pdsgen::cli
