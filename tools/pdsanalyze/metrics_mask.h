// Metrics of a threshold (dither) mask (man/pdsanalyze.1): for each threshold fraction the binary
// pattern's low-frequency power, void-and-cluster energy, clumping, nearest-neighbour spacing
// and a wrap-seam check; and for the mask whether it is a permutation and how flat its
// histogram is. All periodic. Standard library only.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace pdsgen::analyze {

// A 2D (size[2] == 1) or 3D mask, row-major with x fastest.
struct Mask {
  std::array<std::size_t, 3> size{1, 1, 1};
  std::vector<double> values;
  // Integer masks: the number of representable levels (256 for 8 bit, 65536 for 16 bit); the
  // value v then stands for the interval [v / levels, (v + 1) / levels). 0 for float masks,
  // whose values are used as they are (expected in [0, 1]).
  std::uint64_t levels = 0;
  int dimension() const { return size[2] > 1 ? 3 : 2; }
};

struct MaskOptions {
  std::vector<double> levels{0.1, 0.25, 0.5, 0.75, 0.9};  // threshold fractions in (0, 1)
  double sigma = 1.5;                                     // void-and-cluster Gaussian, pixels
  bool keep_images = false;  // keep patterns and periodograms (2D; slice z = 0 in 3D)
};

struct MaskLevel {
  double level = 0;     // requested fraction f: a pixel is on where its value is below f
  double fraction = 0;  // g, the share of pixels actually on
  std::size_t on = 0;
  double lf = 0;         // mean P over 0 < |k| < f_g (the band below the principal frequency)
  double lf_half = 0;    // mean P over 0 < |k| < f_g / 2
  double vc_energy = 0;  // Gaussian energy of the minority pixels / white-noise expectation
  double adjacent_fraction = 0;  // minority pixels with another within sqrt(2)
  double touching = 0;           // minority pixels with another among their 8 (3D: 26) neighbours
  // The largest radially averaged P: rings 1/L wide (L the smallest extent) over
  // 0 < |k| <= 1/2, skipping rings of fewer than kMinRingFrequencies; and its |k|.
  double ring_peak = 0;
  double ring_peak_frequency = 0;
  double rho_p01 = 0;  // 1st percentile of minority nearest-neighbour distances / d_hex
  double seam = 0;     // close pairs across the wrap seam / mean across interior lines
  // With keep_images: the pattern (0/1, x fastest) and its periodogram with DC centred.
  std::vector<std::uint8_t> pattern;
  std::vector<float> periodogram;
};

// Rings of the radial average with fewer frequencies are left out of ring_peak: the noise of
// their mean (a white pattern's sd is sqrt(2 / count)) would decide the maximum.
inline constexpr std::size_t kMinRingFrequencies = 64;

struct MaskMetrics {
  std::array<std::size_t, 3> size{1, 1, 1};
  bool permutation = false;  // every value occurs once
  double flat = 0;           // Kolmogorov-Smirnov distance of the value distribution from uniform
  // The mask's values as a signal (a per-pixel random number): the periodogram of the values
  // with the mean removed, over N times their variance (white noise: 1), averaged over
  // 0 < |k| < 1/8 cycles per pixel.
  double grey_low_band = 0;
  // The share of the periodic 2x2 windows (every z slice in 3D) of the f = 0.5 level whose
  // diagonal pixels are equal and whose adjacent pixels differ (white noise: 1/8).
  double checkerboard = 0;
  std::vector<MaskLevel> levels;
};

// Throws pdsgen::Error(invalid_argument) for an empty mask or a level outside (0, 1).
MaskMetrics analyze_mask(const Mask& mask, const MaskOptions& options = {});

// The pieces, for tests and reuse. `on` holds 0/1 per pixel.
double mask_value(const Mask& mask, std::size_t i);  // normalised value in [0, 1]
std::vector<std::uint8_t> threshold(const Mask& mask, double level);
MaskLevel pattern_metrics(const std::array<std::size_t, 3>& size,
                          const std::vector<std::uint8_t>& on, double sigma, bool keep_images);
double grey_low_band(const Mask& mask);
double checkerboard_fraction(const std::array<std::size_t, 3>& size,
                             const std::vector<std::uint8_t>& on);

}  // namespace pdsgen::analyze
