// The mean of per-run values with its standard error, for the statistical tests: the sample
// standard deviation s of one run is measured, not assumed, and the error of the mean is
// s / sqrt(runs).
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace pdsgen_test {

struct Estimate {
  double mean = 0;
  double sd = 0;  // sample standard deviation of one run
  double se = 0;  // standard error of the mean
  std::size_t runs = 0;
};

inline Estimate estimate(const std::vector<double>& values) {
  Estimate e;
  e.runs = values.size();
  for (double v : values) e.mean += v;
  e.mean /= static_cast<double>(e.runs);
  double ss = 0;
  for (double v : values) ss += (v - e.mean) * (v - e.mean);
  e.sd = std::sqrt(ss / static_cast<double>(e.runs - 1));
  e.se = e.sd / std::sqrt(static_cast<double>(e.runs));
  return e;
}

}  // namespace pdsgen_test
