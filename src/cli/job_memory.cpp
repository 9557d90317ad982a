// Job memory estimate (job_memory.h). Each phase is the sum of what is alive at once; the job's
// peak is the largest phase. Figures per part:
// - sampling: the channels already sampled (estimated_result_bytes each) plus the sampler's
//   own peak (estimated_peak_bytes, a measured bound);
// - threshold masks: estimated_peak_bytes() of the mask's parameters while one mask is built
//   (its own ranks included), 4 bytes per pixel for each finished one (its ranks);
// - --input: the file's bytes (read whole) plus the parsed points, at most one per
//   kMinBytesPerPoint bytes of file, each (d + 1) doubles in vectors that may have doubled
//   their capacity while growing;
// - writing: every channel's points or ranks plus the largest output's buffers
//   (io::output_peak_bytes);
// - a map (--density, --radius-map): its float texels, in every phase.
#include "job_memory.h"

#include <sys/stat.h>

#include <algorithm>

#include "pdsgen/describe_bytes.h"
#include "pdsgen/error.h"
#include "pdsgen/io/output.h"
#include "pdsgen/io/read_points.h"

namespace pdsgen::cli {
namespace {

constexpr double kRankBytesPerPixel = 4;
// The shortest text line holding a point is "0 0\n" (2D) or "0 0 0\n" (3D); binary formats need
// 4 bytes per coordinate, so text is the worst case.
double min_bytes_per_point(int dimension) {
  return 2.0 * dimension;
}
// A vector grown by push_back may hold up to twice its size while it reallocates.
constexpr double kGrowthFactor = 2;

double file_bytes(const std::string& path) {
  struct stat info;
  if (::stat(path.c_str(), &info) != 0 || !S_ISREG(info.st_mode)) return 0;
  return static_cast<double>(info.st_size);
}

double pixels_of(const SamplerParams& p) {
  double n = 1;
  for (int axis = 0; axis < p.dimension; ++axis) n *= p.extent[axis];
  return n;
}

JobMemory job_memory_reading(const Options& options, double input_bytes) {
  const SamplerParams& params = options.sampler;
  const double channels = options.channels;
  JobMemory peak;
  auto consider = [&](double bytes, const std::string& phase) {
    if (!(bytes <= peak.bytes)) peak = {bytes, phase};  // NaN and inf win, too
  };

  double per_channel = 0;  // what each finished channel keeps until the end
  double points = 0;       // points per channel
  if (options.mask == io::Mask::threshold) {
    const double pixels = pixels_of(params);
    per_channel = kRankBytesPerPixel * pixels;
    consider((channels - 1) * per_channel + estimated_peak_bytes(options.threshold),
             "building the threshold mask");
  } else if (!options.input.empty()) {
    const double file = input_bytes;
    points = file / min_bytes_per_point(params.dimension);
    per_channel = points * sizeof(double) * (params.dimension + 1);
    consider(file + kGrowthFactor * per_channel, "reading '" + options.input + "'");
  } else {
    per_channel = estimated_result_bytes(params);
    points = per_channel / (sizeof(double) * (params.dimension + 1));
    consider((channels - 1) * per_channel + estimated_peak_bytes(params), "sampling");
  }
  for (const io::OutputPlan& plan : options.outputs) {
    consider(channels * per_channel + io::output_peak_bytes(plan, params, options.channels, points),
             "writing '" + plan.path + "'");
  }
  // A map (--density) stays for the whole job.
  if (params.spacing)
    peak.bytes += sizeof(float) * static_cast<double>(params.spacing->values.size());
  return peak;
}

}  // namespace

JobMemory job_memory(const Options& options) {
  return job_memory_reading(options, file_bytes(options.input));
}

std::uint64_t input_byte_limit(const Options& options) {
  // The estimate grows with the input's size: bisect for the largest size within the budget.
  const double budget = static_cast<double>(options.sampler.max_memory_bytes);
  const auto fits = [&](double bytes) {
    return job_memory_reading(options, bytes).bytes <= budget;
  };
  double low = 0, high = static_cast<double>(io::kMaxPointFileBytes);
  if (fits(high)) return io::kMaxPointFileBytes;
  for (int step = 0; step < 64; ++step) {
    const double middle = (low + high) / 2;
    (fits(middle) ? low : high) = middle;
  }
  return static_cast<std::uint64_t>(low);
}

void check_memory_budget(const Options& options) {
  const JobMemory need = job_memory(options);
  const double limit = static_cast<double>(options.sampler.max_memory_bytes);
  if (need.bytes <= limit) return;
  throw Error(ErrorCode::resource_limit, "max_memory_bytes",
              "the job needs " + std::string(need.bytes < 1e300 ? "about " : "") +
                  describe_bytes(need.bytes) + " while " + need.phase + ", over the limit of " +
                  describe_bytes(limit) + " (use a smaller --tile, fewer --channels or a larger " +
                  "--max-memory)");
}

}  // namespace pdsgen::cli
