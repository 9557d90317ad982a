// Internal, not installed: the void-and-cluster kernels of threshold_mask(), exposed to the
// mask benchmark (tools/bench_masks.cpp) so that it can measure other schedules. Unstable: it
// changes whenever the mask's construction does.
#pragma once

#include <vector>

#include "pdsgen/mask.h"

namespace pdsgen::detail {

// Ranks below `until` * N (after the lattice levels) are filled with a Gaussian of `sigma` pixels
// cut off at `cutoff` pixels; each new stage recomputes the energies. The last stage's `until`
// must be 1.
struct MaskStage {
  double until = 1.0;
  double sigma = 1.5;
  double cutoff = 4.5;
};
struct MaskKernel {
  std::vector<MaskStage> stages;
  // Void-and-cluster ranks up to this fraction; the pixels left are ordered by the sparse
  // side's construction (nested lattice Poisson-disk sets, shells) among themselves and get
  // the highest ranks, the sparsest last. 1: void-and-cluster to the end.
  double dense_levels = 0.85;
};
// The schedule threshold_mask() uses (see mask_threshold.cpp for the measurements).
MaskKernel default_mask_kernel();
ThresholdMask threshold_mask(const ThresholdParams& params, const MaskKernel& kernel,
                             const ProgressCallback& progress = {});
// estimated_peak_bytes(params) for another schedule.
double estimated_peak_bytes(const ThresholdParams& params, const MaskKernel& kernel);

}  // namespace pdsgen::detail
