// Builds pdsgen's CLI11 application and turns an argument vector into Options: parsing, the
// checks that need several options at once, the sampler's own validation and the output plans,
// so that every usage error is reported before any sampling.
#include "options.h"

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <ostream>

#include "arguments.h"
#include "command_line.h"
#include "diagnostics.h"
#include "pdsgen/io/slice_counter.h"
#include "pdsgen/rng.h"
#include "pdsgen/version.h"

namespace pdsgen::cli {
namespace {

// The values CLI11 fills in, before they are checked together.
struct Arguments {
  int dimension = 2;
  std::string tile = "512";
  double radius = 4.0;
  std::string seed = "1";
  double time = 0.0;
  std::string count;
  std::string max_memory = "8G";
  std::string boundary = "periodic";
  std::vector<std::string> outputs;
  std::string type;
  std::string format;
  std::string mask = "dots";
  int channels = 1;
  std::string input;
  std::string density;
  std::string radius_map;
  double radius_max = 0;
  std::string conflict = "max";
  int map_depth = 0;
  std::string layout = "slices";
  bool normalize = false;
  bool json = false;
  bool quiet = false;
  bool progress = false;
  bool no_progress = false;
  int threads = 0;  // 0: not given, the machine's hardware threads
};

// The names of each enumerated option's values (io/names.h); the first is the default.
const Names<Boundary> kBoundaries = names_from(io::kBoundaryNames);
const Names<io::SampleType> kTypes = names_from(io::kSampleTypeNames);
const Names<io::Mask> kMasks = names_from(io::kMaskNames);
// Formats standard output (-o -) can take.
const Names<io::Format> kStreamFormats{{std::string(io::name(io::Format::csv)), io::Format::csv},
                                       {std::string(io::name(io::Format::txt)), io::Format::txt},
                                       {std::string(io::name(io::Format::json)), io::Format::json}};
const Names<io::VolumeLayout> kLayouts = names_from(io::kLayoutNames);
const Names<ConflictRule> kConflicts = names_from(io::kConflictNames);

// CLI11 converts "-1" to 2^64-1 for unsigned options; refuse signs instead.
const CLI::Validator kUnsigned(
    [](std::string& value) -> std::string {
      return value.find_first_of("+-") == std::string::npos
                 ? ""
                 : "'" + value + "' is not an unsigned integer";
    },
    "");

// Digits only (after an optional sign): CLI11 reads "4.0" as 4.0 and then calls it out of range.
const CLI::Validator kInteger(
    [](std::string& value) -> std::string {
      const std::size_t digits = value.find_first_not_of("+-") == 0 ? 0 : 1;
      return !value.empty() && value.find_first_not_of("0123456789", digits) == std::string::npos
                 ? ""
                 : "'" + value + "' is not an integer";
    },
    "");

// The app and the options whose presence (not only value) matters.
struct App {
  CLI::App app{"pdsgen: tileable blue-noise (maximal Poisson-disk) point sets and masks.",
               "pdsgen"};
  Arguments args;
  CLI::Option* dimension = nullptr;
  CLI::Option* radius = nullptr;
  CLI::Option* seed = nullptr;
  CLI::Option* boundary = nullptr;
  CLI::Option* time = nullptr;
  CLI::Option* count = nullptr;
  CLI::Option* type = nullptr;
  CLI::Option* format = nullptr;
  CLI::Option* layout = nullptr;
  CLI::Option* density = nullptr;
  CLI::Option* radius_map = nullptr;
  CLI::Option* radius_max = nullptr;
  CLI::Option* conflict = nullptr;
  CLI::Option* map_depth = nullptr;
};

// The arguments recorded in the outputs: all but --threads, which changes how the work is
// done and not one byte of it, so that every thread count writes the same files.
std::vector<std::string> recorded_args(const std::vector<std::string>& args) {
  std::vector<std::string> kept;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--threads") {
      ++i;  // and its value
    } else if (args[i].rfind("--threads=", 0) != 0) {
      kept.push_back(args[i]);
    }
  }
  return kept;
}

std::unique_ptr<App> build_app() {
  auto cli = std::make_unique<App>();
  CLI::App& app = cli->app;
  Arguments& a = cli->args;
  // Help and version are added last so that --help lists the groups as pattern, output, misc.
  app.set_help_flag();
  app.footer(std::string(kExitStatusHelp) +
             "\nExamples:\n  pdsgen --tile 512 --radius 4 -o mask.exr\n"
             "  pdsgen --tile 64x64x32 --radius 3 -o 'vol_%03d.png'\n"
             "See man pdsgen for the formats and the guarantees.");
  app.get_formatter()->column_width(34);

  const std::string pattern = "Pattern (lengths in box units: one unit is one image pixel)";
  cli->dimension =
      app.add_option("--dim", a.dimension, "Dimension: 2 or 3 (a WxHxD --tile implies 3)")
          ->check(CLI::IsMember({2, 3}))
          ->capture_default_str()
          ->group(pattern);
  app.add_option("--tile", a.tile,
                 "Tile size: N (a square or, with --dim 3, a cube), WxH or WxHxD; positive reals "
                 "such as 97.5x61.25 (whole numbers for images)")
      ->type_name("N|WxH|WxHxD")
      ->capture_default_str()
      ->group(pattern);
  cli->radius = app.add_option("--radius", a.radius,
                               "Minimum distance R between points, in box units; with --mask "
                               "threshold, the radius of the mask's Poisson-disk level "
                               "[threshold default: 3]; with a map, the radius where the "
                               "density is 1 and the unit of --time")
                    ->type_name("R")
                    ->capture_default_str()
                    ->group(pattern);
  cli->seed = app.add_option("--seed", a.seed,
                             "Random seed (unsigned 64-bit); the same seed gives the same bytes")
                  ->check(kUnsigned)
                  ->type_name("S")
                  ->capture_default_str()
                  ->group(pattern);
  cli->time = app.add_option("--time", a.time,
                             "Stop at dimensionless time TAU (darts per unit volume times the "
                             "volume of a ball of radius R/2) [default: run to saturation]")
                  ->type_name("TAU")
                  ->group(pattern);
  cli->count = app.add_option("--count", a.count,
                              "Stop after the first N points in arrival order [default: run to "
                              "saturation]; excludes --time")
                   ->check(kUnsigned)
                   ->type_name("N")
                   ->group(pattern);
  cli->boundary =
      app.add_option("--boundary", a.boundary,
                     "periodic: the tile wraps (outputs tile seamlessly); bounded: a plain box")
          ->check(one_of(kBoundaries))
          ->type_name(names_of(kBoundaries))
          ->capture_default_str()
          ->group(pattern);

  const std::string output = "Output";
  app.add_option("-o,--output", a.outputs,
                 "Write FILE; repeat for several files of one pattern. The extension picks the "
                 "format: " +
                     io::known_extensions() +
                     ". A 3D image name needs a slice counter such as vol_%03d.png, or --layout "
                     "atlas; - writes a point list to standard output (see --format) [default: "
                     "print a summary line]")
      ->type_name("FILE")
      ->allow_extra_args(false)  // one file per -o: "-o a.csv b.csv" is an error
      ->group(output);
  cli->format =
      app.add_option("--format", a.format, "Format of -o - (standard output) [default: csv]")
          ->check(one_of(kStreamFormats))
          ->type_name(names_of(kStreamFormats))
          ->group(output);
  cli->type = app.add_option("--type", a.type,
                             "Sample type of images and .ply [defaults: .png uint8, .exr half, "
                             ".tif uint16, .ply float]")
                  ->check(one_of(kTypes))
                  ->type_name(names_of(kTypes))
                  ->group(output);
  app.add_option("--mask", a.mask,
                 "What images hold: dots (the type's maximum at the pixel of each point, 0 "
                 "elsewhere), distance (to the nearest point: pixels in half/float, d/R clamped "
                 "to 1 in uint8/uint16), cells (the nearest point's random value), threshold (a "
                 "full-rank blue-noise dither mask)")
      ->check(one_of(kMasks))
      ->type_name(names_of(kMasks))
      ->capture_default_str()
      ->group(output);
  cli->layout = app.add_option("--layout", a.layout,
                               "3D images: slices (one file per z-slice) or atlas (one image, "
                               "slices left to right, top to bottom, ceil(sqrt(D)) columns)")
                    ->check(one_of(kLayouts))
                    ->type_name(names_of(kLayouts))
                    ->capture_default_str()
                    ->group(output);
  app.add_option("--channels", a.channels,
                 "Image channels, each an independent pattern (seeds derived from --seed)")
      ->check(kInteger)
      ->check(CLI::Range(1, 4))
      ->type_name("1..4")
      ->capture_default_str()
      ->group(output);
  app.add_option("--input", a.input,
                 "Rasterize the points of FILE (.csv .txt .ply .npy, in box units, inside "
                 "--tile) instead of sampling [default: sample]")
      ->type_name("FILE")
      ->group(pattern);
  const std::string spacing = "Variable density (man pdsgen: VARIABLE DENSITY)";
  cli->density =
      app.add_option("--density", a.density,
                     "Relative point density map (PNG/EXR/TIFF, first channel; integer images as "
                     "value/max), stretched over the tile: radius --radius / v^(1/d), no points "
                     "where v = 0; 3D: slices named with a counter, or an atlas with --map-depth")
          ->type_name("FILE")
          ->group(spacing);
  cli->radius_map =
      app.add_option(
             "--radius-map", a.radius_map,
             "Radius map in box units instead of a density (values > 0); excludes --density")
          ->type_name("FILE")
          ->group(spacing);
  cli->radius_max = app.add_option("--radius-max", a.radius_max,
                                   "Largest radius anywhere, a cap where the density is small "
                                   "[default: from the map's smallest positive value, or its "
                                   "largest radius]")
                        ->type_name("R")
                        ->group(spacing);
  cli->conflict = app.add_option("--conflict", a.conflict,
                                 "When two points conflict: max (closer than the larger radius) "
                                 "or sum (closer than the mean of the radii)")
                      ->check(one_of(kConflicts))
                      ->type_name(names_of(kConflicts))
                      ->capture_default_str()
                      ->group(spacing);
  cli->map_depth = app.add_option("--map-depth", a.map_depth,
                                  "A 3D tile's map is one atlas image of D slices (like "
                                  "--layout atlas)")
                       ->check(kInteger)
                       ->check(CLI::Range(1, 65536))
                       ->type_name("D")
                       ->group(spacing);
  app.add_flag("--normalize", a.normalize,
               "Point lists: write coordinates divided by the tile extents (in [0, 1])")
      ->group(output);

  const std::string misc = "Misc";
  app.add_flag("--json", a.json,
               "Print a JSON summary on stdout (parameters, points, coverage, CPU seconds, files)")
      ->group(misc);
  app.add_flag("-q,--quiet", a.quiet, "Print no summary line, warnings or progress")->group(misc);
  app.add_flag("--progress", a.progress, "Show progress on stderr even when it is not a terminal")
      ->group(misc);
  app.add_flag("--no-progress", a.no_progress,
               "Never show progress [default: show it when stderr is a terminal]")
      ->group(misc);
  app.add_option("--max-memory", a.max_memory,
                 "Refuse jobs whose estimated peak memory exceeds SIZE: bytes, or a number with "
                 "K, M, G or T (powers of 1024), e.g. 512M or 1.5G")
      ->type_name("SIZE")
      ->capture_default_str()
      ->group(misc);
  app.add_option("--threads", a.threads,
                 "Threads for sampling, masks and images (the output is the same for every N) "
                 "[default: the machine's hardware threads]")
      ->check(kInteger)
      ->check(CLI::Range(1, kMaxThreads))
      ->type_name("N")
      ->group(misc);
  app.set_version_flag("--version", version_text(), "Print 'pdsgen <version>' and exit")
      ->group(misc);
  app.set_help_flag("-h,--help", "Print this help and exit")->group(misc);
  return cli;
}

// A seed: decimal digits, or hexadecimal after 0x, that fit in 64 bits (CLI11 would wrap
// 2^64 to 0 without a word).
std::uint64_t parse_seed(const std::string& text) {
  const bool hex = text.size() > 2 && text[0] == '0' && (text[1] == 'x' || text[1] == 'X');
  const char* const first = text.data() + (hex ? 2 : 0);
  const char* const end = text.data() + text.size();
  std::uint64_t value = 0;
  const auto [next, error] = std::from_chars(first, end, value, hex ? 16 : 10);
  if (error == std::errc() && next == end && first != end) return value;
  throw UsageError{"--seed: '" + text + "' is not an unsigned 64-bit integer (decimal or 0x hex)"};
}

// A whole number of points: digits, or a real such as 1e6 that is a whole number below 2^64.
std::uint64_t parse_count(const std::string& text) {
  const char* const end = text.data() + text.size();
  std::uint64_t value = 0;
  const auto [next, error] = std::from_chars(text.data(), end, value);
  if (error == std::errc() && next == end && !text.empty()) return value;
  double real = 0;
  const auto [real_end, real_error] = std::from_chars(text.data(), end, real);
  if (real_error == std::errc() && real_end == end && !text.empty() && real == std::floor(real) &&
      real >= 0 && real < 18446744073709551616.0) {
    return static_cast<std::uint64_t>(real);
  }
  throw UsageError{"--count: '" + text + "' is not a whole number of points below 2^64"};
}

// The map options: one map, and its options only with it.
void check_map_conflicts(const App& cli, io::Mask mask) {
  const Arguments& a = cli.args;
  const bool density = cli.density->count() > 0, radius_map = cli.radius_map->count() > 0;
  if (density && radius_map) {
    throw UsageError{"--density: cannot be combined with --radius-map (one map per run)"};
  }
  const std::string map = density ? "--density" : "--radius-map";
  if (!density && !radius_map) {
    for (const CLI::Option* option : {cli.radius_max, cli.conflict, cli.map_depth}) {
      if (option->count() > 0) {
        throw UsageError{option->get_name() + ": applies with --density or --radius-map only"};
      }
    }
    return;
  }
  if (!a.input.empty()) {
    throw UsageError{map + ": cannot be combined with --input (the points are read, not sampled)"};
  }
  if (mask == io::Mask::threshold) {
    throw UsageError{map + ": cannot be combined with --mask threshold"};
  }
}

// Pairs of options that cannot be combined. Checked here rather than with CLI11's excludes(),
// whose help text lists the pairs in an order that changes from run to run.
void check_conflicts(const App& cli) {
  const Arguments& a = cli.args;
  if (cli.time->count() > 0 && cli.count->count() > 0) {
    throw UsageError{"--time: cannot be combined with --count (one stop rule per run)"};
  }
  if (a.progress && a.no_progress) {
    throw UsageError{"--progress: cannot be combined with --no-progress"};
  }
  if (a.progress && a.quiet) throw UsageError{"--progress: cannot be combined with --quiet"};
  const bool streamed =
      std::find(a.outputs.begin(), a.outputs.end(), io::kStandardOutputPath) != a.outputs.end();
  if (cli.format->count() > 0 && !streamed) {
    throw UsageError{
        "--format: applies to -o - (standard output) only; files take the format "
        "of their extension"};
  }
  if (a.json && streamed) {
    throw UsageError{"--json: cannot be combined with -o - (both would use standard output)"};
  }
  const io::Mask mask = value_of(kMasks, a.mask);
  if (mask == io::Mask::threshold) {
    if (cli.time->count() > 0 || cli.count->count() > 0) {
      throw UsageError{"--mask threshold: ranks every pixel; --time and --count do not apply"};
    }
    if (a.boundary != "periodic") throw UsageError{"--mask threshold: masks are always periodic"};
    if (!a.input.empty()) {
      throw UsageError{
          "--input: cannot be combined with --mask threshold (the mask makes its own "
          "point sets)"};
    }
  }
  check_map_conflicts(cli, mask);
  if (!a.input.empty()) {
    if (cli.time->count() > 0 || cli.count->count() > 0) {
      throw UsageError{
          "--input: the points are read, not sampled; --time and --count do not apply"};
    }
    if (a.channels > 1 && mask != io::Mask::cells) {
      throw UsageError{"--channels: with --input every channel would hold the same " + a.mask +
                       " pattern; only --mask cells gives independent channels of one point set"};
    }
  }
}

SamplerParams sampler_params(const App& cli) {
  const Arguments& a = cli.args;
  const std::vector<double> extents = parse_tile_option(a.tile);
  SamplerParams params;
  const bool dimension_given = cli.dimension->count() > 0;
  if (extents.size() == 3) {
    if (dimension_given && a.dimension == 2) {
      throw UsageError{"--dim: 2 conflicts with the three extents of --tile " + a.tile};
    }
    params.dimension = 3;
  } else if (extents.size() == 2) {
    if (a.dimension == 3) {
      throw UsageError{"--tile: '" + a.tile + "' has two extents; --dim 3 needs N or WxHxD"};
    }
    params.dimension = 2;
  } else {
    params.dimension = a.dimension;
  }
  for (int axis = 0; axis < params.dimension; ++axis) {
    params.extent[axis] = extents.size() == 1 ? extents[0] : extents[axis];
  }
  params.radius = a.radius;
  params.seed = parse_seed(a.seed);
  params.max_memory_bytes = parse_byte_size_option("--max-memory", a.max_memory);
  params.threads = a.threads > 0 ? a.threads : hardware_threads();
  // A threshold mask and --input sample no continuous point set: keep the sampler's checks of
  // the tile without its radius rules (extent > 2R, the grid's size and memory), with a radius
  // that makes the grid a few cells. Their own memory is checked with the job's (job_memory.h).
  // A map's radii are known once run() has read it, which then validates the parameters.
  const bool sampled = value_of(kMasks, a.mask) != io::Mask::threshold && a.input.empty();
  const bool mapped = cli.density->count() > 0 || cli.radius_map->count() > 0;
  if (!sampled || mapped) {
    if (!(std::isfinite(a.radius) && a.radius > 0)) {
      throw UsageError{"--radius: must be a finite number above 0"};
    }
    double smallest = params.extent[0];
    for (int axis = 1; axis < params.dimension; ++axis) {
      smallest = std::min(smallest, params.extent[axis]);
    }
    params.radius = std::isfinite(smallest) && smallest > 0 ? smallest / 4 : 0.25;
  }
  params.boundary = value_of(kBoundaries, a.boundary);
  if (cli.time->count() > 0) {
    params.stop = StopRule::time;
    params.time = a.time;
  } else if (cli.count->count() > 0) {
    params.stop = StopRule::count;
    params.count = parse_count(a.count);
  }
  SamplerParams checked = params;
  // Whether a count fits depends on the map's radii: run() checks it with the map.
  if (mapped && checked.stop == StopRule::count) checked.stop = StopRule::saturation;
  checked.validate();
  params.radius = a.radius;
  return params;
}

// The file a path names, for the "written twice" check: its directory absolute, with symbolic
// links followed and "." and ".." resolved ("./a.csv" and "sub/../a.csv" are "a.csv"). The name
// itself is kept: an output replaces a symbolic link rather than writing through it.
std::string resolved_path(const std::string& path) {
  if (path == io::kStandardOutputPath) return path;
  namespace fs = std::filesystem;
  std::error_code error;
  const fs::path absolute = fs::absolute(path, error).lexically_normal();
  if (error) return path;
  const fs::path directory = fs::weakly_canonical(absolute.parent_path(), error);
  return ((error ? absolute.parent_path() : directory) / absolute.filename()).string();
}

// --density / --radius-map with --radius-max and --map-depth, checked against the tile (the file
// itself is read by run()).
MapFile map_file(const App& cli, const SamplerParams& params) {
  const Arguments& a = cli.args;
  MapFile map;
  if (cli.density->count() == 0 && cli.radius_map->count() == 0) return map;
  map.kind = cli.density->count() > 0 ? SpacingKind::density : SpacingKind::radius;
  map.path = map.kind == SpacingKind::density ? a.density : a.radius_map;
  map.atlas_depth = a.map_depth;
  const std::string option = map_option(map.kind);
  if (map.path.empty()) throw UsageError{option + ": needs a file name"};
  if (cli.radius_max->count() > 0) {
    if (!(std::isfinite(a.radius_max) && a.radius_max > 0)) {
      throw UsageError{"--radius-max: must be a finite number above 0"};
    }
    if (map.kind == SpacingKind::density && a.radius_max < params.radius) {
      throw UsageError{
          fmt::format("--radius-max: {} is below --radius {} (the radius where the "
                      "density is 1; smaller densities have larger radii)",
                      a.radius_max, params.radius)};
    }
  }
  std::string error;
  const bool slices = io::find_slice_counter(map.path, error).has_value();
  if (!error.empty()) throw UsageError{option + ": '" + map.path + "': " + error};
  if (params.dimension == 2) {
    if (slices) {
      throw UsageError{option + ": '" + map.path +
                       "' names slices of a 3D map; a 2D tile takes one image"};
    }
    if (cli.map_depth->count() > 0) throw UsageError{"--map-depth: applies to 3D tiles only"};
  } else if (slices && cli.map_depth->count() > 0) {
    throw UsageError{"--map-depth: '" + map.path +
                     "' names slices; --map-depth splits one atlas image"};
  } else if (!slices && cli.map_depth->count() == 0) {
    throw UsageError{option +
                     ": a 3D tile needs a 3D map: slices named with a counter "
                     "(map_%03d.png) or one atlas image with --map-depth D"};
  }
  return map;
}

std::vector<io::OutputPlan> output_plans(const App& cli, const SamplerParams& params) {
  const Arguments& a = cli.args;
  if (cli.layout->count() > 0 && params.dimension == 2) {
    throw UsageError{"--layout: applies to images of a 3D pattern only"};
  }
  io::OutputOptions options;
  if (cli.type->count() > 0) options.type = value_of(kTypes, a.type);
  options.mask = value_of(kMasks, a.mask);
  options.layout = value_of(kLayouts, a.layout);
  options.normalize = a.normalize;
  if (cli.format->count() > 0) options.stdout_format = value_of(kStreamFormats, a.format);
  std::vector<io::OutputPlan> plans;
  std::map<std::string, std::string> files;  // resolved destination -> as given
  for (const std::string& path : a.outputs) {
    plans.push_back(io::plan_output(path, params, options));
    for (const std::string& file : plans.back().files) {
      const auto [at, added] = files.emplace(resolved_path(file), file);
      if (!added) {
        throw UsageError{"-o: '" + file + "' is written twice" +
                         (at->second == file ? "" : " (as '" + at->second + "')")};
      }
    }
  }
  return plans;
}

}  // namespace

std::string version_text() {
  return std::string("pdsgen ") + PDSGEN_VERSION_STRING;
}

std::uint64_t channel_seed(std::uint64_t seed, int channel) {
  return channel == 0 ? seed : derive_seed(seed, static_cast<std::uint64_t>(channel));
}

std::string help_text() {
  return build_app()->app.help();
}

ParseOutcome parse_options(const std::vector<std::string>& args, std::ostream& out,
                           std::ostream& err) {
  std::unique_ptr<App> cli = build_app();
  std::vector<const char*> argv{"pdsgen"};
  for (const std::string& arg : args) argv.push_back(arg.c_str());
  ParseOutcome outcome;
  try {
    cli->app.parse(static_cast<int>(argv.size()), argv.data());
    check_conflicts(*cli);
    Options options;
    options.sampler = sampler_params(*cli);
    options.outputs = output_plans(*cli, options.sampler);
    options.mask = value_of(kMasks, cli->args.mask);
    options.channels = cli->args.channels;
    options.input = cli->args.input;
    options.map = map_file(*cli, options.sampler);
    options.map_radius_max = cli->radius_max->count() > 0 ? cli->args.radius_max : 0.0;
    options.sampler.conflict = value_of(kConflicts, cli->args.conflict);
    if (options.mask == io::Mask::threshold) {
      ThresholdParams& t = options.threshold;
      t.dimension = options.sampler.dimension;
      for (int axis = 0; axis < t.dimension; ++axis) {
        const double extent = options.sampler.extent[axis];
        if (extent != std::floor(extent) || extent < 1 || extent > kMaxImageSide) {
          throw UsageError{"--tile: a threshold mask needs whole-number extents from 1 to 65536"};
        }
        t.size[axis] = static_cast<int>(extent);
      }
      t.radius = cli->radius->count() > 0 ? cli->args.radius : 0.0;
      t.seed = options.sampler.seed;
      t.threads = options.sampler.threads;
      t.validate();
      options.sampler.radius = t.radius > 0 ? t.radius : kDefaultMaskRadius;
    }
    options.json = cli->args.json;
    options.quiet = cli->args.quiet;
    if (cli->args.progress) options.progress = true;
    if (cli->args.no_progress || cli->args.quiet) options.progress = false;
    options.command_line = command_line(recorded_args(args));
    outcome.options = std::move(options);
  } catch (const CLI::Success& e) {  // --help, --version
    cli->app.exit(e, out, err);
    outcome.exit = ExitCode::success;
  } catch (const CLI::ParseError& e) {
    err << usage_message(e.what()) << '\n';
    outcome.exit = ExitCode::usage;
  } catch (const UsageError& e) {
    err << usage_message(e.what) << '\n';
    outcome.exit = ExitCode::usage;
  } catch (const Error& e) {
    err << usage_message(describe(e)) << '\n';
    outcome.exit = exit_code_for(e.code());
  }
  return outcome;
}

}  // namespace pdsgen::cli
