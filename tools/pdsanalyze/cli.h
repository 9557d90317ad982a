// pdsanalyze's command line: CLI11 fills Options, run() does the work. Separate from main.cpp so
// the tests can parse argument vectors in process.
#pragma once

#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "exit_code.h"
#include "metrics_mask.h"
#include "metrics_points.h"

namespace pdsgen::analyze {

// Exit status (the toolkit's codes): 0 the report was printed (and the pictures written), 1 a file
// could not be read, a picture or the report not written, 2 bad arguments. Repeated in --help
// and man/pdsanalyze.1.
using cli::ExitCode;

inline constexpr const char* kExitStatusHelp =
    "Exit status: 0 success, 1 unreadable input, unwritable picture or report, 2 usage error. "
    "SIGINT, "
    "SIGTERM and SIGHUP end pdsanalyze at once, killed by the signal (no partial picture).";

struct Options {
  std::string input;
  bool mask = false;
  std::string tile;         // empty: from the file's provenance
  bool normalized = false;  // coordinates are divided by the tile extents
  PointOptions points;
  MaskOptions masks;
  int atlas_depth = 0;  // masks: slices in an atlas image
  bool json = false;
  std::string plot_dir;  // empty: no pictures
  // --max-memory: masks larger than mask_pixel_limit() of it are refused before decoding.
  std::uint64_t max_memory = std::uint64_t{8} << 30;
};

// Parses argv. On --help/--version or a usage error, prints to out/err and returns the exit
// code to end with; otherwise returns std::nullopt and fills `options`.
std::optional<ExitCode> parse_command_line(int argc, const char* const* argv, Options& options,
                                           std::ostream& out, std::ostream& err);

ExitCode run(const Options& options, std::ostream& out, std::ostream& err);

int cli_main(int argc, const char* const* argv);

}  // namespace pdsgen::analyze
