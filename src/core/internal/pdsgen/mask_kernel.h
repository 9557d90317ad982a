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
  // The final swap pass (mask_threshold.cpp, swap_pass(); 0 passes: none): pixels within
  // `swap_reach` (on each axis) whose ranks lie in [swap_low, swap_high) * N and differ by at
  // most swap_gap * N swap ranks where that lowers the rank field's Gaussian energy (width
  // swap_sigma) and that plus swap_levels times the change of the levels' Gaussian energies
  // (width swap_level_sigma).
  int swap_passes = 0;
  double swap_sigma = 2.0;
  int swap_reach = 1;
  double swap_low = 0.15, swap_high = 0.85, swap_gap = 0.05;
  double swap_levels = 0.3, swap_level_sigma = 1.5;
};
// The schedule threshold_mask() uses for masks of `dimension` (see mask_threshold.cpp for the
// measurements).
MaskKernel default_mask_kernel(int dimension);
ThresholdMask threshold_mask(const ThresholdParams& params, const MaskKernel& kernel,
                             const ProgressCallback& progress = {});
// estimated_peak_bytes(params) for another schedule.
double estimated_peak_bytes(const ThresholdParams& params, const MaskKernel& kernel);

}  // namespace pdsgen::detail
