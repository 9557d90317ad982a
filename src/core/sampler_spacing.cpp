// The variable-density engine (SamplerParams::spacing; SAMPLER.md, "Variable density"): the
// instantiations of sampler_engine.h with a map, in a unit of their own.
#include <pdsgen/sampler.h>

#include "sampler_engine.h"

namespace pdsgen {

PointSet sample_variable(const SamplerParams& params, SampleStats* stats,
                         const ProgressCallback& progress) {
  if (params.dimension == 2) return Sampler<2, true>(params).run(stats, progress);
  return Sampler<3, true>(params).run(stats, progress);
}

}  // namespace pdsgen
