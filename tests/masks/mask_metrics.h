// Small periodic metrics of binary patterns, written for these tests so that they do not
// depend on the analysis tool (tools/pdsanalyze); definitions as in man/pdsanalyze.1.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace pdsgen::test {

// The pattern of a rank mask at fraction f: pixel on where rank < round(f * N).
std::vector<std::uint8_t> threshold_pattern(const std::vector<std::uint32_t>& rank, double f);

// LF_half of a width x width pattern (width a power of two): the mean of the normalised
// periodogram P(k) = |FFT(b - g)|^2 / (N g (1 - g)) over 0 < |k| / width < f_g / 2, f_g = sqrt(g)
// for g <= 1/2 and sqrt(1 - g) above. White noise: 1.
double lf_half(const std::vector<std::uint8_t>& on, int width);

// The grey-value low band of a width x width rank mask (width a power of two): the periodogram
// of the ranks with the mean removed, over N times their variance (white noise: 1), averaged
// over 0 < |k| / width < 1/8.
double grey_low_band(const std::vector<std::uint32_t>& rank, int width);

// The share of minority pixels (the on pixels when g <= 1/2, else the off ones) that have
// another minority pixel among their 8 neighbours (within sqrt(2)), on the torus.
double adjacent_fraction(const std::vector<std::uint8_t>& on, int width, int height);

// Seam statistic: minority pairs that touch (8-neighbourhood) across the wrap seams (column 0
// with column W-1, row 0 with row H-1), divided by the mean count across one interior column
// or row boundary. A tileable pattern gives about 1.
double seam_ratio(const std::vector<std::uint8_t>& on, int width, int height);

}  // namespace pdsgen::test
