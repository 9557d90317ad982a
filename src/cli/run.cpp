// Runs one pdsgen job: warn about lossy outputs, sample, write every output into staging,
// commit them together, print the summary. Errors become one line on stderr and an exit code.
#include "run.h"

#include <cmath>
#include <ctime>
#include <new>
#include <ostream>

#include <fmt/format.h>

#include "diagnostics.h"
#include "job_memory.h"
#include "pdsgen/io/output.h"
#include "pdsgen/io/provenance.h"
#include "pdsgen/io/staged_files.h"
#include "progress.h"
#include "read_points.h"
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
// there are points.
std::string lossy_dots_warning(const Options& options) {
  if (options.quiet || !has_image(options) || options.mask != io::Mask::dots ||
      !options.input.empty() || options.sampler.radius >= std::sqrt(2.0)) {
    return "";
  }
  return fmt::format(
      "pdsgen: warning: --radius {} < sqrt(2): two points can share a pixel, so an image can "
      "show fewer dots than there are points\n",
      options.sampler.radius);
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

}  // namespace

std::string warnings(const Options& options) {
  return lossy_dots_warning(options) + merged_ranks_warnings(options);
}

ExitCode run(const Options& options, Console& console) {
  try {
    check_memory_budget(options);
    for (const io::OutputPlan& plan : options.outputs) {
      if (io::is_image(plan.format)) io::load_image_writer(plan.path);
    }
    console.err << warnings(options);
    Progress progress(console.err, options.progress.value_or(console.err_is_terminal));
    // One pass per channel; the fraction shown spans all of them.
    std::size_t shown = 0;
    int channel = 0;
    std::string label;
    const auto on_progress = [&](double fraction) {
      const auto permille =
          static_cast<std::size_t>((channel + fraction) * 1000 / options.channels);
      if (permille != shown) progress.step(shown = permille, 1000, label);
      return true;
    };
    io::Pattern pattern;
    pattern.radius = options.sampler.radius;
    const double start = cpu_seconds();
    for (channel = 0; channel < options.channels; ++channel) {
      const std::uint64_t seed = channel_seed(options.sampler.seed, channel);
      pattern.seeds.push_back(seed);
      if (options.mask == io::Mask::threshold) {
        ThresholdParams params = options.threshold;
        params.seed = seed;
        label = fmt::format("threshold mask {}", io::tile_text(options.sampler));
        progress.status(label + "...");
        pattern.masks.push_back(threshold_mask(params, on_progress));
      } else if (!options.input.empty()) {
        // One point set serves every channel (cells values differ by the channel's seed).
        if (channel == 0) {
          pattern.points.push_back(io::read_points(options.input, options.sampler.dimension,
                                                   options.sampler.extent,
                                                   options.sampler.boundary));
        } else {
          pattern.points.push_back(pattern.points.front());
        }
      } else {
        SamplerParams params = options.sampler;
        params.seed = seed;
        label = fmt::format("sampling {} at radius {}", io::tile_text(options.sampler),
                            options.sampler.radius);
        progress.status(label + "...");
        pattern.points.push_back(sample(params, nullptr, on_progress));
      }
    }
    const double elapsed = cpu_seconds() - start;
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

    const io::Provenance provenance{version_text(), options.command_line, options.sampler};
    io::StagedFiles staging;
    std::size_t total = 0;
    for (const io::OutputPlan& plan : options.outputs) total += plan.files.size();
    std::size_t done = 0;
    for (const io::OutputPlan& plan : options.outputs) {
      io::write_output(plan, pattern, provenance, staging,
                       [&](std::size_t index, const std::string& file) {
                         progress.step(done + index, total, "writing " + file);
                       });
      done += plan.files.size();
    }
    staging.commit();
    progress.clear();

    RunSummary summary{options.sampler, count, coverage, elapsed, staging.destinations()};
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
      console.err << "pdsgen: error: " << one_line(e.what()) << '\n';
    }
    return code;
  } catch (const std::bad_alloc&) {
    console.err << "pdsgen: error: out of memory\n";
  } catch (const std::exception& e) {
    console.err << "pdsgen: error: " << one_line(e.what()) << '\n';
  }
  return ExitCode::failure;
}

}  // namespace pdsgen::cli
