// See mask_metrics.h. A plain radix-2 FFT is enough at the test sizes (256^2).
#include "mask_metrics.h"

#include <cmath>
#include <complex>
#include <stdexcept>
#include <utility>

namespace pdsgen::test {
namespace {

using Complex = std::complex<double>;

void fft(std::vector<Complex>& a) {
  const std::size_t n = a.size();
  for (std::size_t i = 1, j = 0; i < n; ++i) {
    std::size_t bit = n >> 1;
    for (; j & bit; bit >>= 1) j ^= bit;
    j ^= bit;
    if (i < j) std::swap(a[i], a[j]);
  }
  for (std::size_t len = 2; len <= n; len <<= 1) {
    const double angle = -2 * M_PI / static_cast<double>(len);
    for (std::size_t i = 0; i < n; i += len) {
      for (std::size_t k = 0; k < len / 2; ++k) {
        const Complex w = std::polar(1.0, angle * static_cast<double>(k));
        const Complex u = a[i + k], v = a[i + k + len / 2] * w;
        a[i + k] = u + v;
        a[i + k + len / 2] = u - v;
      }
    }
  }
}

bool minority_on(const std::vector<std::uint8_t>& on) {
  std::size_t count = 0;
  for (std::uint8_t v : on) count += v;
  return 2 * count <= on.size();
}

}  // namespace

std::vector<std::uint8_t> threshold_pattern(const std::vector<std::uint32_t>& rank, double f) {
  const auto cut = static_cast<std::uint32_t>(std::lround(f * static_cast<double>(rank.size())));
  std::vector<std::uint8_t> on(rank.size());
  for (std::size_t i = 0; i < rank.size(); ++i) on[i] = rank[i] < cut;
  return on;
}

namespace {
// The 2D DFT of a width x width signal (width a power of two), rows then columns.
std::vector<Complex> fft2(std::vector<Complex> a, int width) {
  if (static_cast<std::size_t>(width) * width != a.size() || (width & (width - 1)) != 0) {
    throw std::invalid_argument("test metrics: a square power-of-two pattern");
  }
  std::vector<Complex> line(width);
  for (int y = 0; y < width; ++y) {  // rows, then columns
    for (int x = 0; x < width; ++x) line[x] = a[static_cast<std::size_t>(y) * width + x];
    fft(line);
    for (int x = 0; x < width; ++x) a[static_cast<std::size_t>(y) * width + x] = line[x];
  }
  for (int x = 0; x < width; ++x) {
    for (int y = 0; y < width; ++y) line[y] = a[static_cast<std::size_t>(y) * width + x];
    fft(line);
    for (int y = 0; y < width; ++y) a[static_cast<std::size_t>(y) * width + x] = line[y];
  }
  return a;
}

// The mean of |a(k)|^2 / scale over 0 < |k| / width < limit.
double band_mean(const std::vector<Complex>& a, int width, double limit, double scale) {
  double sum = 0;
  std::size_t count = 0;
  for (int y = 0; y < width; ++y) {
    for (int x = 0; x < width; ++x) {
      const int kx = x <= width / 2 ? x : x - width, ky = y <= width / 2 ? y : y - width;
      const double k = std::sqrt(static_cast<double>(kx) * kx + ky * ky) / width;
      if (k <= 0 || k >= limit) continue;
      sum += std::norm(a[static_cast<std::size_t>(y) * width + x]) / scale;
      ++count;
    }
  }
  return count ? sum / static_cast<double>(count) : 0.0;
}
}  // namespace

double lf_half(const std::vector<std::uint8_t>& on, int width) {
  const std::size_t n = on.size();
  double g = 0;
  for (std::uint8_t v : on) g += v;
  g /= static_cast<double>(n);
  std::vector<Complex> a(n);
  for (std::size_t i = 0; i < n; ++i) a[i] = on[i] - g;
  const double fg = std::sqrt(g <= 0.5 ? g : 1 - g);
  return band_mean(fft2(std::move(a), width), width, fg / 2, static_cast<double>(n) * g * (1 - g));
}

double grey_low_band(const std::vector<std::uint32_t>& rank, int width) {
  const std::size_t n = rank.size();
  std::vector<Complex> a(n);
  double mean = 0, var = 0;
  for (std::size_t i = 0; i < n; ++i) mean += rank[i];
  mean /= static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    a[i] = rank[i] - mean;
    var += (rank[i] - mean) * (rank[i] - mean);
  }
  var /= static_cast<double>(n);
  return band_mean(fft2(std::move(a), width), width, 1.0 / 8, static_cast<double>(n) * var);
}

double adjacent_fraction(const std::vector<std::uint8_t>& on, int width, int height) {
  const std::uint8_t minority = minority_on(on) ? 1 : 0;
  std::size_t total = 0, touching = 0;
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      if (on[static_cast<std::size_t>(y) * width + x] != minority) continue;
      ++total;
      bool touch = false;
      for (int dy = -1; dy <= 1 && !touch; ++dy) {
        for (int dx = -1; dx <= 1 && !touch; ++dx) {
          if (dx == 0 && dy == 0) continue;
          const int qx = (x + dx + width) % width, qy = (y + dy + height) % height;
          touch = on[static_cast<std::size_t>(qy) * width + qx] == minority;
        }
      }
      touching += touch;
    }
  }
  return total ? static_cast<double>(touching) / static_cast<double>(total) : 0.0;
}

double seam_ratio(const std::vector<std::uint8_t>& on, int width, int height) {
  const std::uint8_t minority = minority_on(on) ? 1 : 0;
  auto at = [&](int x, int y) {
    return on[static_cast<std::size_t>((y + height) % height) * width + (x + width) % width] ==
           minority;
  };
  // Pairs (x-1, y) - (x, y + dy) across the boundary left of column x, and likewise for rows.
  auto across_column = [&](int x) {
    std::size_t pairs = 0;
    for (int y = 0; y < height; ++y) {
      if (!at(x - 1, y)) continue;
      for (int dy = -1; dy <= 1; ++dy) pairs += at(x, y + dy);
    }
    return static_cast<double>(pairs);
  };
  auto across_row = [&](int y) {
    std::size_t pairs = 0;
    for (int x = 0; x < width; ++x) {
      if (!at(x, y - 1)) continue;
      for (int dx = -1; dx <= 1; ++dx) pairs += at(x + dx, y);
    }
    return static_cast<double>(pairs);
  };
  double interior = 0;
  for (int x = 1; x < width; ++x) interior += across_column(x);
  for (int y = 1; y < height; ++y) interior += across_row(y);
  interior /= static_cast<double>(width - 1 + height - 1);
  const double seam = (across_column(0) + across_row(0)) / 2;
  return interior > 0 ? seam / interior : (seam > 0 ? INFINITY : 1.0);
}

}  // namespace pdsgen::test
