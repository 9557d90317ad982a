// Runs one pdsgen job: warn about lossy outputs, sample, write every output into staging,
// commit them together, print the summary. Errors become one line on stderr and an exit code.
#include "run.h"

#include <algorithm>
#include <cmath>
#include <ctime>
#include <new>
#include <ostream>

#include <fmt/format.h>

#include "diagnostics.h"
#include "float_rounding.h"
#include "job_memory.h"
#include "pdsgen/io/output.h"
#include "pdsgen/io/provenance.h"
#include "pdsgen/io/read_points.h"
#include "pdsgen/io/staged_files.h"
#include "pdsgen/io/test_hold.h"
#include "progress.h"
#include "summary.h"

namespace pdsgen::cli {
namespace {

double cpu_seconds() {
  return static_cast<double>(std::clock()) / CLOCKS_PER_SEC;
}

bool has_image(const Options& options) {
  for (const io::OutputPlan& plan : options.outputs) {
    if (io::is_image(plan.format)) return true;
  }
  return false;
}

// Below R = sqrt(2) two points can fall into one pixel: the image then shows fewer dots than
// there are points. With a map, R is its smallest radius.
std::string lossy_dots_warning(const Options& options, double smallest_radius) {
  if (options.quiet || !has_image(options) || options.mask != io::Mask::dots ||
      !options.input.empty() || smallest_radius >= std::sqrt(2.0)) {
    return "";
  }
  if (!options.map.path.empty()) {
    return fmt::format(
        "pdsgen: warning: {}: the smallest radius, {:.3g}, is below sqrt(2): two points can "
        "share a pixel, so an image can show fewer dots than there are points\n",
        map_option(options.map.kind), smallest_radius);
  }
  return fmt::format(
      "pdsgen: warning: --radius {} < sqrt(2): two points can share a pixel, so an image can "
      "show fewer dots than there are points\n",
      smallest_radius);
}

// A threshold mask stores rank r of N as (r + 0.5) / N. A type with b significant bits keeps
// those apart only while N < 2^b: from N = 2^b on, neighbouring ranks in [0.5, 1) round to one
// value (half: b = 11, 2048 pixels; float: b = 24, 4096 x 4096). Integer types hold levels by
// design, not ranks.
std::string merged_ranks_warnings(const Options& options) {
  std::string out;
  if (options.quiet || options.mask != io::Mask::threshold) return out;
  const ThresholdParams& t = options.threshold;
  const double pixels =
      static_cast<double>(t.size[0]) * t.size[1] * (t.dimension == 3 ? t.size[2] : 1);
  for (const io::OutputPlan& plan : options.outputs) {
    if (!plan.type || !io::is_image(plan.format)) continue;
    const int bits = *plan.type == io::SampleType::half      ? 11
                     : *plan.type == io::SampleType::float32 ? 24
                                                             : 0;
    if (bits == 0 || pixels < std::ldexp(1.0, bits)) continue;
    out += fmt::format(
        "pdsgen: warning: {}: {} keeps threshold ranks distinct only below {} pixels; this mask "
        "has {}, so neighbouring ranks share a value{}\n",
        plan.path, io::name(*plan.type), std::ldexp(1.0, bits), pixels,
        bits == 11 ? " (--type float keeps them below 4096x4096)" : "");
  }
  return out;
}

// Points that all lie within one pixel were most likely written with --normalize (coordinates in
// [0, 1]) and read into a tile of pixels: every image shows them as one dot.
void warn_if_sub_pixel(const Options& options, const PointSet& points, std::ostream& err) {
  if (options.quiet || !has_image(options) || points.size() < 2) return;
  std::string spans;
  for (int axis = 0; axis < points.dimension; ++axis) {
    double low = points.point(0)[axis], high = low;
    for (std::size_t i = 1; i < points.size(); ++i) {
      low = std::min(low, points.point(i)[axis]);
      high = std::max(high, points.point(i)[axis]);
    }
    if (high - low >= 1) return;
    spans += fmt::format("{}{:.3g}", axis ? " x " : "", high - low);
  }
  err << "pdsgen: warning: --input: the " << points.size() << " points span less than a pixel ("
      << spans << "): every image shows them as one dot; were they written with --normalize?\n";
}

// A float .ply (the default type) of a sampled set can hold pairs closer than R: the floats of a
// large tile are coarser than the gap between R and the closest pairs.
void warn_if_float_breaks_radius(const Options& options, const io::Pattern& pattern,
                                 std::ostream& err) {
  // With a map the distance that must hold differs from pair to pair; --type double keeps it.
  if (options.quiet || !options.input.empty() || !options.map.path.empty() ||
      pattern.points.empty()) {
    return;
  }
  for (const io::OutputPlan& plan : options.outputs) {
    if (plan.format != io::Format::ply || plan.type != io::SampleType::float32) continue;
    const std::size_t close =
        pairs_closer_as_floats(pattern.points.front(), options.sampler.radius);
    if (close == 0) continue;
    err << fmt::format(
        "pdsgen: warning: '{}': {} pair{} of points {} closer than --radius {} once rounded to "
        "float; --type double keeps the exact coordinates\n",
        plan.path, close, close == 1 ? "" : "s", close == 1 ? "is" : "are", options.sampler.radius);
  }
}

// Reads the map into options.sampler.spacing and validates the sampler's parameters with it;
// the map's errors name its option. Returns what the warnings and the provenance need.
LoadedMap attach_map(Options& options) {
  LoadedMap loaded = load_spacing_map(options.map, options.sampler, options.map_radius_max);
  options.sampler.spacing = loaded.map;
  try {
    options.sampler.validate();
  } catch (const Error& e) {
    if (e.field() != "spacing") throw;
    std::string message = e.what();
    if (message.rfind("spacing: ", 0) == 0) message.erase(0, 9);
    throw Error(e.code(), map_field(options.map.kind), options.map.path + ": " + message);
  }
  return loaded;
}

}  // namespace

std::string warnings(const Options& options, double smallest_radius) {
  return lossy_dots_warning(options,
                            smallest_radius > 0 ? smallest_radius : options.sampler.radius) +
         merged_ranks_warnings(options);
}

ExitCode run(const Options& given, Console& console) {
  Options options = given;  // the map, once read, joins the sampler's parameters
  try {
    LoadedMap map;
    if (!options.map.path.empty()) map = attach_map(options);
    check_memory_budget(options);
    for (const io::OutputPlan& plan : options.outputs) {
      if (io::is_image(plan.format)) io::load_image_writer(plan.path);
    }
    console.err << warnings(options, map.smallest_radius);
    Progress progress(console.err, options.progress.value_or(console.err_is_terminal));
    // One pass per channel; the fraction shown spans all of them.
    std::size_t shown = 0;
    int channel = 0;
    std::string label;
    const char* phase = "";
    const auto on_progress = [&](double fraction) {
      const auto permille =
          static_cast<std::size_t>((channel + fraction) * 1000 / options.channels);
      if (permille != shown) {
        progress.step(shown = permille, 1000, label);
        io::test_hold(phase);
      }
      return true;
    };
    io::Pattern pattern;
    pattern.radius = options.sampler.radius;
    pattern.threads = options.sampler.threads;
    const double start = cpu_seconds();
    for (channel = 0; channel < options.channels; ++channel) {
      const std::uint64_t seed = channel_seed(options.sampler.seed, channel);
      pattern.seeds.push_back(seed);
      if (options.mask == io::Mask::threshold) {
        ThresholdParams params = options.threshold;
        params.seed = seed;
        label = fmt::format("threshold mask {}", io::tile_text(options.sampler));
        phase = "threshold";
        progress.status(label + "...");
        pattern.masks.push_back(threshold_mask(params, on_progress));
      } else if (!options.input.empty()) {
        // One point set serves every channel (cells values differ by the channel's seed).
        if (channel == 0) {
          pattern.points.push_back(io::read_points(options.input, options.sampler.dimension,
                                                   options.sampler.extent, options.sampler.boundary,
                                                   input_byte_limit(options)));
          warn_if_sub_pixel(options, pattern.points.front(), console.err);
        } else {
          pattern.points.push_back(pattern.points.front());
        }
      } else {
        SamplerParams params = options.sampler;
        params.seed = seed;
        label = fmt::format("sampling {} at radius {}", io::tile_text(options.sampler),
                            options.sampler.radius);
        phase = "sampling";
        progress.status(label + "...");
        pattern.points.push_back(sample(params, {nullptr, on_progress}));
      }
    }
    const double elapsed = cpu_seconds() - start;
    warn_if_float_breaks_radius(options, pattern, console.err);
    // The summary describes channel 0 (a threshold mask reports its Poisson-disk level).
    std::size_t count = 0;
    double coverage = 0;
    if (!pattern.points.empty()) {
      count = pattern.points.front().size();
      coverage = pattern.points.front().coverage();
    } else {
      const ThresholdMask& mask = pattern.masks.front();
      count = mask.radius_level;
      coverage = static_cast<double>(count) * ball_volume(mask.grid.dimension, mask.radius / 2) /
                 static_cast<double>(mask.grid.pixels());
    }

    const io::Provenance provenance{version_text(), options.command_line, options.sampler,
                                    options.input,  options.map.path,     map.hash};
    io::StagedFiles staging;
    std::size_t total = 0;
    for (const io::OutputPlan& plan : options.outputs) {
      if (!plan.to_standard_output()) total += plan.files.size();
    }
    std::size_t done = 0;
    for (const io::OutputPlan& plan : options.outputs) {
      if (plan.to_standard_output()) continue;
      io::write_output(plan, pattern, provenance, staging,
                       [&](std::size_t index, const std::string& file) {
                         io::test_hold("writing");
                         progress.step(done + index, total, "writing " + file);
                       });
      done += plan.files.size();
    }
    // Standard output last before the commit: when it fails, no file has been replaced.
    for (const io::OutputPlan& plan : options.outputs) {
      if (plan.to_standard_output()) io::write_standard_output(plan, pattern, provenance);
    }
    io::test_hold("committing");
    staging.commit();
    progress.clear();

    RunSummary summary{options.sampler,  count,   coverage, elapsed, staging.destinations(),
                       options.map.path, map.hash};
    if (options.json) {
      console.out << summary_json(summary, version_text()) << '\n';
    } else if (options.outputs.empty() && !options.quiet) {
      console.out << summary_line(summary) << '\n';
    }
    console.out.flush();
    return ExitCode::success;
  } catch (const Error& e) {
    const ExitCode code = exit_code_for(e.code());
    if (code == ExitCode::usage) {
      console.err << usage_message(describe(e)) << '\n';
    } else {
      // I/O messages name the file, which says more than the option would.
      console.err << kPdsgenReporter.failure(e.what()) << '\n';
    }
    return code;
  } catch (const std::bad_alloc&) {
    console.err << kPdsgenReporter.failure("out of memory") << '\n';
  } catch (const std::exception& e) {
    console.err << kPdsgenReporter.failure(e.what()) << '\n';
  }
  return ExitCode::failure;
}

}  // namespace pdsgen::cli
