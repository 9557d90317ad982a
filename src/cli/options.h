// The command line: pdsgen's options, parsed by CLI11 into one struct that run() executes.
// Parsing is a pure function of the argument vector (no terminal, no files), so tests drive it
// in process.
#pragma once

#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "exit_code.h"
#include "pdsgen/io/output.h"
#include "pdsgen/mask.h"
#include "pdsgen/sampler.h"
#include "spacing_map.h"

namespace pdsgen::cli {

// The exit status in pdsgen's words, for the --help epilogue and the tests (man/pdsgen.1 too).
inline constexpr const char* kExitStatusHelp =
    "Exit status: 0 success, 1 runtime or I/O failure (no new file is left), 2 usage error. "
    "SIGINT, SIGTERM and SIGHUP end pdsgen at once, killed by the signal (no new file is left).";

struct Options {
  // The pattern. Validated (SamplerParams::validate()) during parsing.
  SamplerParams sampler;
  // One entry per -o, in order; each checked against the pattern (format, type, layout).
  std::vector<io::OutputPlan> outputs;
  // What images hold (the same for every -o).
  io::Mask mask = io::Mask::dots;
  // Independent patterns, one per image channel, 1 to 4. Channel 0 uses --seed itself (so one
  // channel gives the single-channel pattern), channel c > 0 uses derive_seed(seed, c).
  int channels = 1;
  // --input: rasterize this point list instead of sampling.
  std::string input;
  // --density or --radius-map: read by run() into sampler.spacing (parsing reads no file),
  // with map_radius_max (--radius-max, 0 when not given) as its radius_max. sampler.conflict
  // holds --conflict.
  MapFile map;
  double map_radius_max = 0;
  // --mask threshold: the mask's parameters (radius 0 when --radius was not given).
  ThresholdParams threshold;
  // Print a JSON summary on stdout instead of the summary line.
  bool json = false;
  // No summary line, no warnings, no progress (errors are still reported).
  bool quiet = false;
  // Progress on stderr: forced on or off, or nullopt for "when stderr is a terminal".
  std::optional<bool> progress;
  // The command as given, shell-quoted, with the program name as "pdsgen": recorded in the
  // outputs' metadata. argv[0]'s path is left out so that the same command run from another
  // directory or build gives the same bytes.
  std::string command_line;
};

struct ParseOutcome {
  // Set when there is work to do.
  std::optional<Options> options;
  // Otherwise the status to exit with: success after --help or --version (printed on `out`),
  // usage after a bad argument (one line on `err`).
  ExitCode exit = ExitCode::success;
};

// Parses the arguments after the program name.
ParseOutcome parse_options(const std::vector<std::string>& args, std::ostream& out,
                           std::ostream& err);

// The full --help text (for tests and the man-page check).
std::string help_text();

// "pdsgen <version>".
std::string version_text();

// The seed of image channel `channel` (see Options::channels).
std::uint64_t channel_seed(std::uint64_t seed, int channel);

}  // namespace pdsgen::cli
