// Command-line parsing and the analysis run (cli.h).
#include "cli.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <limits>
#include <new>
#include <optional>
#include <sstream>

#include <pdsgen/error.h>
#include <pdsgen/io/standard_output.h>
#include <pdsgen/mask.h>
#include <pdsgen/version.h>
#include <CLI/CLI.hpp>

#include "arguments.h"
#include "images.h"
#include "pdsgen/io/read_points.h"
#include "pdsgen/io/test_hold.h"
#include "plots.h"
#include "report.h"

namespace pdsgen::analyze {
namespace {

using cli::parse_number;
using cli::positive_up_to;
using cli::UsageError;

// Every error is one line: "pdsanalyze: <what>." and, for usage errors, " See 'pdsanalyze --help'."
const cli::Reporter kReporter{"pdsanalyze", "pdsanalyze: "};

void report(std::ostream& err, const std::string& what, bool usage) {
  err << (usage ? kReporter.usage(what) : kReporter.failure(what)) << "\n";
}

// Library field -> pdsanalyze option: the one table of the mapping.
const cli::FieldOptions kFieldOptions{
    {"extent", "--tile"},  // Points::extent
    {"tile", "--tile"},    // the tile grammar (io::parse_tile)
    {"radius", "--radius"}, {"method", "--spectrum"}, {"max_frequency", "--max-frequency"},
};

const cli::Names<SpectrumMethod> kSpectrumMethods{{"auto", SpectrumMethod::automatic},
                                                  {"direct", SpectrumMethod::direct},
                                                  {"fft", SpectrumMethod::fft}};

std::vector<double> parse_levels(const std::string& text) {
  std::vector<double> out;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    const std::optional<double> v = parse_number(item);
    if (!v || !(*v > 0 && *v < 1))
      throw UsageError{"--levels: '" + item + "' is not a fraction in (0, 1)"};
    out.push_back(*v);
  }
  if (out.empty()) throw UsageError{"--levels: empty list"};
  return out;
}

}  // namespace

std::optional<ExitCode> parse_command_line(int argc, const char* const* argv, Options& o,
                                           std::ostream& out, std::ostream& err) {
  CLI::App app{
      "pdsanalyze: spectra, pair correlation, maximality and pictures for the point sets "
      "and masks pdsgen writes (all metrics periodic)."};
  app.footer(std::string("\nExamples:\n  pdsanalyze points.csv --tile 512 --json\n"
                         "  pdsanalyze points.ply --plot figures\n"
                         "  pdsanalyze mask.png --mask --levels 0.1,0.5\n\n") +
             kExitStatusHelp);
  app.set_version_flag("--version", std::string("pdsanalyze ") + PDSGEN_VERSION_STRING);
  std::string levels = "0.1,0.25,0.5,0.75,0.9";
  std::string method = "auto";
  app.add_option("input", o.input,
                 "Point list (.csv .txt .ply .npy) or, with --mask, a mask image (.png .exr .tif; "
                 "'vol_%03d.png' for 3D slices)")
      ->required();
  auto* points = app.add_option_group("points", "Point sets");
  points->add_option("--tile", o.tile,
                     "Tile size N, WxH or WxHxD in the file's units (default: the tile recorded "
                     "in a pdsgen PLY)");
  points
      ->add_option("--radius", o.points.radius,
                   "Minimum distance R, the scale of spectrum_low, coverage and g(r) (default: "
                   "the measured minimum distance)")
      ->check(positive_up_to(std::numeric_limits<double>::infinity()));
  points->add_flag("--normalized", o.normalized,
                   "Coordinates are divided by the tile extents (pdsgen --normalize)");
  points
      ->add_option("--max-frequency", o.points.max_frequency,
                   "Periodogram range in units of 1/a, a = (V/N)^(1/d) the mean spacing; above "
                   "0, at most 64")
      ->check(positive_up_to(kMaxFrequency))
      ->capture_default_str();
  points->add_option("--spectrum", method, "Periodogram method: auto, direct or fft")
      ->check(cli::one_of(kSpectrumMethods))
      ->capture_default_str();
  auto* masks = app.add_option_group("masks", "Threshold masks");
  masks->add_flag("--mask", o.mask, "Analyse the input as a threshold mask");
  masks->add_option("--levels", levels, "Threshold fractions, comma separated")
      ->capture_default_str();
  masks
      ->add_option("--depth", o.atlas_depth,
                   "3D mask stored as an atlas (pdsgen --layout atlas): the number of slices")
      ->check(CLI::Range(1, kMaxImageSide));
  auto* output = app.add_option_group("output", "Output");
  output->add_flag("--json", o.json, "Print the report as JSON");
  output->add_option("--plot", o.plot_dir, "Write pictures (PNG, SVG) into this directory");
  std::string max_memory = "8G";
  output
      ->add_option("--max-memory", max_memory,
                   "Refuse masks whose analysis could need more than SIZE (64 bytes a pixel) "
                   "before decoding them, and point lists over SIZE/9 bytes: bytes, or a number "
                   "with K, M, G or T")
      ->capture_default_str();

  // CLI11 2.1.2 loops forever on an empty argument after the input (it matches a nameless
  // option group): refuse empty arguments before it sees them. Found by fuzzing
  // (data/fuzz/regressions/pdsanalyze_args/).
  for (int i = 1; i < argc; ++i) {
    if (argv[i][0] == '\0') {
      report(err,
             "argument " + std::to_string(i) + " is empty" +
                 (i > 1 ? " (after '" + std::string(argv[i - 1]) + "')" : std::string()),
             true);
      return ExitCode::usage;
    }
  }
  try {
    app.parse(argc, argv);
    o.masks.levels = parse_levels(levels);
    o.max_memory = cli::parse_byte_size_option("--max-memory", max_memory);
    o.points.method = cli::value_of(kSpectrumMethods, method);
    if (o.mask && (!o.tile.empty() || o.points.radius > 0 || o.normalized))
      throw UsageError{"--tile, --radius and --normalized apply to point sets, not to --mask"};
    if (!o.mask && o.atlas_depth > 0) throw UsageError{"--depth applies to --mask only"};
    o.masks.keep_images = !o.plot_dir.empty();
  } catch (const CLI::CallForHelp&) {
    out << app.help();
    return ExitCode::success;
  } catch (const CLI::CallForVersion&) {
    out << app.version() << "\n";
    return ExitCode::success;
  } catch (const CLI::ParseError& e) {
    report(err, e.what(), true);
    return ExitCode::usage;
  } catch (const UsageError& e) {
    report(err, e.what, true);
    return ExitCode::usage;
  }
  return std::nullopt;
}

ExitCode run(const Options& o, std::ostream& out, std::ostream& err) {
  try {
    if (o.mask) {
      const Mask mask = read_mask(o.input, o.atlas_depth, mask_pixel_limit(o.max_memory));
      io::test_hold("analysis");
      const MaskMetrics m = analyze_mask(mask, o.masks);
      out << (o.json ? mask_json(m) : mask_text(m));
      if (!o.plot_dir.empty()) write_mask_plots(o.plot_dir, m);
      return ExitCode::success;
    }
    io::PointFile file = io::read_point_file(o.input, io::point_file_limit(o.max_memory));
    Points pts;
    pts.dimension = file.dimension;
    if (!o.tile.empty()) {
      const std::vector<double> t = cli::parse_tile_option(o.tile);
      if (t.size() == 1) {
        pts.extent = {t[0], t[0], file.dimension == 3 ? t[0] : 1.0};
      } else if (static_cast<int>(t.size()) == file.dimension) {
        pts.extent = {t[0], t[1], t.size() > 2 ? t[2] : 1.0};
      } else {
        report(err,
               "--tile " + o.tile + " has " + std::to_string(t.size()) + " extents but " + o.input +
                   " holds " + std::to_string(file.dimension) + "D points",
               true);
        return ExitCode::usage;
      }
    } else if (file.tile) {
      pts.extent = *file.tile;
    } else {
      report(err, o.input + " records no tile size: give --tile", true);
      return ExitCode::usage;
    }
    if (o.normalized || file.normalized)
      for (std::size_t i = 0; i < file.positions.size(); ++i)
        file.positions[i] *= pts.extent[i % file.dimension];
    pts.positions = std::move(file.positions);
    PointOptions point_options = o.points;
    if (file.float_coordinates) {
      // Half the spacing of floats at the largest coordinate (scaled, for normalized files).
      double largest = 0;
      for (const double v : pts.positions) largest = std::max(largest, std::abs(v));
      const double scale = o.normalized || file.normalized
                               ? *std::max_element(pts.extent.begin(), pts.extent.end())
                               : 1.0;
      const float stored = static_cast<float>(largest / scale);
      point_options.coordinate_error =
          scale * (std::nextafter(stored, std::numeric_limits<float>::infinity()) - stored) / 2;
    }
    io::test_hold("analysis");
    const PointMetrics m = analyze_points(pts, point_options);
    out << (o.json ? points_json(m) : points_text(m));
    if (!o.plot_dir.empty())
      write_point_plots(o.plot_dir, m, std::filesystem::path(o.input).filename().string());
    return ExitCode::success;
  } catch (const UsageError& e) {
    report(err, e.what, true);
    return ExitCode::usage;
  } catch (const Error& e) {
    const bool usage = e.code() == ErrorCode::invalid_argument;
    // The metrics name their fields; say which option that is.
    report(err, cli::describe(e, kFieldOptions), usage);
    return usage ? ExitCode::usage : ExitCode::failure;
  } catch (const std::bad_alloc&) {
    report(err, "out of memory", false);
    return ExitCode::failure;
  } catch (const std::exception& e) {
    report(err, e.what(), false);
    return ExitCode::failure;
  }
}

int cli_main(int argc, const char* const* argv) {
  // The report (or --help) is collected and written at the end, checked: a report that does not
  // reach stdout (a full disk under `> report.json`) fails the run.
  std::ostringstream out;
  Options options;
  std::optional<ExitCode> status = parse_command_line(argc, argv, options, out, std::cerr);
  if (!status) status = run(options, out, std::cerr);
  return io::finish_standard_output(out.str(), static_cast<int>(*status), std::cerr,
                                    "pdsanalyze: ");
}

}  // namespace pdsgen::analyze
