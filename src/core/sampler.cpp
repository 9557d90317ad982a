// pdsgen::sample(): validation, the choice of engine (sampler_engine.h), and the count rule's
// cut of the output. This unit instantiates the uniform engine.
#include <pdsgen/error.h>
#include <pdsgen/sampler.h>

#include "sampler_engine.h"
#include "sampler_model.h"

#include <algorithm>
#include <string>
#include <vector>

namespace pdsgen {

PointSet sample_uniform(const SamplerParams& params, SampleStats* stats,
                        const ProgressCallback& progress) {
  if (params.dimension == 2) return Sampler<2, false>(params).run(stats, progress);
  return Sampler<3, false>(params).run(stats, progress);
}

namespace {

// Keeps the `count` earliest points (by time, ties by position in the list), in list order.
void keep_earliest(PointSet& set, std::uint64_t count) {
  std::vector<double> sorted = set.times;
  std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(count - 1),
                   sorted.end());
  const double last = sorted[count - 1];
  const std::size_t below = static_cast<std::size_t>(
      std::count_if(set.times.begin(), set.times.end(), [&](double t) { return t < last; }));
  std::size_t ties_left = count - below;
  std::size_t out = 0;
  const int d = set.dimension;
  for (std::size_t i = 0; i < set.size(); ++i) {
    const double t = set.times[i];
    if (t > last || (t == last && ties_left == 0)) continue;
    if (t == last) --ties_left;
    set.times[out] = t;
    for (int a = 0; a < d; ++a) set.positions[out * d + a] = set.positions[i * d + a];
    if (!set.radii.empty()) set.radii[out] = set.radii[i];
    ++out;
  }
  set.times.resize(out);
  set.positions.resize(out * d);
  set.times.shrink_to_fit();
  set.positions.shrink_to_fit();
  if (!set.radii.empty()) {
    set.radii.resize(out);
    set.radii.shrink_to_fit();
  }
}

}  // namespace

PointSet sample(const SamplerParams& params, const SampleOptions& options) {
  SampleStats* const stats = options.stats;
  const ProgressCallback& progress = options.progress;
  params.validate();
  const detail::SpacingBoundsScope bounds(params);
  // A map that gives `radius` everywhere (a constant density 1) samples with the uniform
  // engine: the same bytes as the run without it, and every radius is `radius`.
  const bool variable = detail::variable_spacing(params);
  PointSet out =
      variable ? sample_variable(params, stats, progress) : sample_uniform(params, stats, progress);
  if (params.spacing && !variable) out.radii.assign(out.size(), params.radius);
  if (stats) stats->estimated_bytes = static_cast<std::uint64_t>(estimated_peak_bytes(params));
  if (params.stop == StopRule::count) {
    if (out.size() < params.count) {
      throw Error(ErrorCode::unsatisfiable, "count",
                  "count: saturation holds " + std::to_string(out.size()) + " points, fewer than " +
                      std::to_string(params.count));
    }
    keep_earliest(out, params.count);
  }
  return out;
}

}  // namespace pdsgen
