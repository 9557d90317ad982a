// Known answers for the mask metrics: a hand-computed 4x4 case, brute-force definitions on
// small odd-sized patterns (the FFT against direct sums), a random permutation (white noise),
// a seam defect, and reading masks through OpenImageIO (8/16-bit PNG, EXR, slices, atlas).
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <filesystem>
#include <numeric>
#include <string>

#include <unistd.h>

#include <pdsgen/rng.h>

#include "helpers/error_matcher.h"
#include "images.h"
#include "metrics_mask.h"

using namespace pdsgen::analyze;

namespace {

constexpr double kPi = 3.14159265358979323846;

// A random permutation of 0 .. n-1 (Fisher-Yates with pdsgen's generator).
std::vector<double> permutation(std::size_t n, std::uint64_t seed) {
  std::vector<double> v(n);
  std::iota(v.begin(), v.end(), 0.0);
  pdsgen::Xoshiro256pp rng(seed);
  for (std::size_t i = n - 1; i > 0; --i) {
    const auto j = static_cast<std::size_t>(rng.uniform() * double(i + 1));
    std::swap(v[i], v[j]);
  }
  return v;
}

long wrap_delta(long d, long n) {
  d %= n;
  if (d < 0) d += n;
  return d <= n / 2 ? d : d - n;
}

// The definitions of man/pdsanalyze.1 (section Masks) evaluated directly: O(N^2) DFT and pair sums.
struct Reference {
  double lf, lf_half, energy, adjacent;
};

Reference reference(std::size_t w, std::size_t h, const std::vector<std::uint8_t>& on,
                    double sigma) {
  const double n = double(w * h);
  double count = 0;
  for (auto b : on) count += b;
  const double g = count / n;
  const bool minority_on = g <= 0.5;
  const double fg = std::sqrt(std::min(g, 1 - g));
  double lf = 0, lf_n = 0, half = 0, half_n = 0;
  for (std::size_t ky = 0; ky < h; ++ky)
    for (std::size_t kx = 0; kx < w; ++kx) {
      if (kx == 0 && ky == 0) continue;
      std::complex<double> s = 0;
      for (std::size_t y = 0; y < h; ++y)
        for (std::size_t x = 0; x < w; ++x)
          s += (on[y * w + x] - g) *
               std::polar(1.0, -2 * kPi * (double(kx * x) / w + double(ky * y) / h));
      const double p = std::norm(s) / (n * g * (1 - g));
      const double fx = double(wrap_delta(long(kx), long(w))) / w;
      const double fy = double(wrap_delta(long(ky), long(h))) / h;
      const double f = std::sqrt(fx * fx + fy * fy);
      if (f < fg) lf += p, lf_n += 1;
      if (f < fg / 2) half += p, half_n += 1;
    }
  double energy = 0, adjacent = 0;
  std::vector<std::size_t> minority;
  for (std::size_t i = 0; i < on.size(); ++i)
    if ((on[i] != 0) == minority_on) minority.push_back(i);
  for (const std::size_t p : minority) {
    bool touching = false;
    for (const std::size_t q : minority) {
      if (p == q) continue;
      const long dx = wrap_delta(long(q % w) - long(p % w), long(w));
      const long dy = wrap_delta(long(q / w) - long(p / w), long(h));
      const double r2 = double(dx * dx + dy * dy);
      energy += std::exp(-r2 / (2 * sigma * sigma));
      if (r2 <= 2) touching = true;
    }
    adjacent += touching;
  }
  return {lf / lf_n, half_n > 0 ? half / half_n : std::nan(""), energy,
          adjacent / double(minority.size())};
}

// sum over d != 0 of the periodic Gaussian on a w x h torus (minimum image per axis).
double gaussian_sum(std::size_t w, std::size_t h, double sigma) {
  double s = 0;
  for (std::size_t y = 0; y < h; ++y)
    for (std::size_t x = 0; x < w; ++x) {
      const double dx = double(wrap_delta(long(x), long(w))),
                   dy = double(wrap_delta(long(y), long(h)));
      s += std::exp(-(dx * dx + dy * dy) / (2 * sigma * sigma));
    }
  return s - 1.0;
}

}  // namespace

TEST_CASE("hand-computed 4x4 case", "[mask]") {
  // Ranks 0..15 (16 levels); the two lowest sit side by side at (0,0) and (1,0). At f = 1/8
  // exactly those two are on (value (v + 0.5) / 16 < 0.125 for v = 0, 1).
  Mask mask;
  mask.size = {4, 4, 1};
  mask.levels = 16;
  mask.values = {0, 1, 5, 9, 2, 10, 6, 14, 3, 11, 7, 15, 4, 12, 8, 13};
  MaskOptions opt;
  opt.levels = {0.125};
  const MaskMetrics m = analyze_mask(mask, opt);
  CHECK(m.permutation);
  CHECK(m.flat == 0.0);  // each of the 16 levels once
  const MaskLevel& l = m.levels[0];
  CHECK(l.on == 2);
  CHECK(l.fraction == 0.125);
  // Both minority pixels touch: adjacent_fraction 1; nearest-neighbour distance 1 for both,
  // over d_hex = sqrt(2 / (sqrt(3) * 2/16)).
  CHECK(l.adjacent_fraction == 1.0);
  CHECK(l.rho_p01 == Approx(1.0 / std::sqrt(2.0 / (std::sqrt(3.0) * 0.125))).epsilon(1e-12));
  // Energy: the one pair counted both ways, 2 exp(-1 / (2 sigma^2)); white-noise expectation
  // n(n-1)/(N-1) sum_{d != 0} G(d) = 2/15 * ((1 + 2 e^(-1/4.5) + e^(-4/4.5))^2 - 1).
  const double s1 = 1 + 2 * std::exp(-1 / 4.5) + std::exp(-4 / 4.5);
  CHECK(l.vc_energy == Approx(2 * std::exp(-1 / 4.5) / (2.0 / 15 * (s1 * s1 - 1))).epsilon(1e-12));
  // B(k) = 1 + exp(-i pi kx / 2): |B|^2 = 2 + 2 cos(pi kx / 2), P = |B|^2 / (16 g (1 - g)) =
  // |B|^2 / 1.75. Below f_g = sqrt(1/8) lie (+-1, 0): |B|^2 = 2, and (0, +-1): 4 — and (1,1)
  // with |f| = sqrt(1/8) exactly, not below. LF = (2 * 2 + 2 * 4) / 4 / 1.75 = 12/7.
  CHECK(l.lf == Approx(12.0 / 7.0).epsilon(1e-12));
  CHECK(std::isnan(l.lf_half));  // no frequency below f_g / 2 = 0.177 on a 4x4 lattice
  // The one close pair crosses the interior x line 0; nothing crosses a seam.
  CHECK(l.seam == 0.0);
}

TEST_CASE("FFT-based mask metrics equal the direct definitions", "[mask]") {
  // Odd and prime sizes exercise the mixed-radix and Bluestein paths.
  for (const auto& [w, h] : {std::pair<std::size_t, std::size_t>{12, 10}, {17, 13}, {9, 16}}) {
    Mask mask;
    mask.size = {w, h, 1};
    mask.values = permutation(w * h, w * 100 + h);
    for (double& v : mask.values) v = (v + 0.5) / double(w * h);  // a float mask
    for (const double level : {0.2, 0.5, 0.8}) {
      const auto on = threshold(mask, level);
      const MaskLevel l = pattern_metrics(mask.size, on, 1.5, false);
      const Reference r = reference(w, h, on, 1.5);
      INFO(w << "x" << h << " level " << level);
      CHECK(l.lf == Approx(r.lf).epsilon(1e-9));
      if (std::isnan(r.lf_half)) {
        CHECK(std::isnan(l.lf_half));
      } else {
        CHECK(l.lf_half == Approx(r.lf_half).epsilon(1e-9));
      }
      const double nm = double(std::min(l.on, w * h - l.on));
      const double expected = nm * (nm - 1) / double(w * h - 1) * gaussian_sum(w, h, 1.5);
      CHECK(l.vc_energy == Approx(r.energy / expected).epsilon(1e-9));
      CHECK(l.adjacent_fraction == Approx(r.adjacent).epsilon(1e-12));
    }
  }
}

TEST_CASE("ring peak and grey-value band equal their direct definitions", "[mask]") {
  // 45 x 52: not square (rings are 1/45 wide, frequencies per axis), odd and even extents.
  const std::size_t w = 45, h = 52, n = w * h;
  Mask mask;
  mask.size = {w, h, 1};
  mask.values = permutation(n, 4512);
  for (double& v : mask.values) v = (v + 0.5) / double(n);
  const auto on = threshold(mask, 0.3);
  double g = 0, mean = 0, variance = 0;
  for (std::size_t i = 0; i < n; ++i) {
    g += on[i];
    mean += mask.values[i];
  }
  g /= double(n);
  mean /= double(n);
  for (const double v : mask.values) variance += (v - mean) * (v - mean) / double(n);
  std::vector<double> ring_sum(w / 2 + 1, 0), ring_n(w / 2 + 1, 0);
  double grey = 0, grey_n = 0;
  for (std::size_t ky = 0; ky < h; ++ky)
    for (std::size_t kx = 0; kx < w; ++kx) {
      if (kx == 0 && ky == 0) continue;
      std::complex<double> b = 0, v = 0;
      for (std::size_t y = 0; y < h; ++y)
        for (std::size_t x = 0; x < w; ++x) {
          const auto e = std::polar(1.0, -2 * kPi * (double(kx * x) / w + double(ky * y) / h));
          b += (on[y * w + x] - g) * e;
          v += (mask.values[y * w + x] - mean) * e;
        }
      const double fx = double(wrap_delta(long(kx), long(w))) / w;
      const double fy = double(wrap_delta(long(ky), long(h))) / h;
      const double f = std::sqrt(fx * fx + fy * fy);
      const auto ring = static_cast<std::size_t>(std::floor(f * double(w) + 0.5));
      if (ring >= 1 && ring <= w / 2) {
        ring_sum[ring] += std::norm(b) / (double(n) * g * (1 - g));
        ring_n[ring] += 1;
      }
      if (f < 0.125) {
        grey += std::norm(v) / (double(n) * variance);
        grey_n += 1;
      }
    }
  double peak = -1, at = 0;
  for (std::size_t r = 1; r <= w / 2; ++r) {
    if (ring_n[r] >= double(kMinRingFrequencies) && ring_sum[r] / ring_n[r] > peak) {
      peak = ring_sum[r] / ring_n[r];
      at = double(r) / double(w);
    }
  }
  REQUIRE(peak > 0);
  const MaskLevel l = pattern_metrics(mask.size, on, 1.5, false);
  CHECK(l.ring_peak == Approx(peak).epsilon(1e-9));
  CHECK(l.ring_peak_frequency == at);
  CHECK(grey_low_band(mask) == Approx(grey / grey_n).epsilon(1e-9));
}

TEST_CASE("random permutation mask is white noise", "[mask]") {
  const std::size_t side = 256, n = side * side;
  Mask mask;
  mask.size = {side, side, 1};
  mask.levels = 65536;  // a 16-bit mask holding every value once
  mask.values = permutation(n, 2024);
  const MaskMetrics m = analyze_mask(mask);
  CHECK(m.permutation);
  CHECK(m.flat == 0.0);
  REQUIRE(m.levels.size() == 5);
  for (const MaskLevel& l : m.levels) {
    INFO("level " << l.level);
    const double g = std::min(l.fraction, 1 - l.fraction);
    // E[P(k)] = N/(N-1) for a random fixed-count pattern; P is ~exponential and independent
    // between k and k' != -k. LF averages ~pi g N / 2 independent values (>= 10300 here, sd
    // <= 0.0099), LF_half a quarter of them (sd <= 0.020); 5 sigma each.
    const double m_lf = kPi * g * double(n) / 2;
    CHECK(std::abs(l.lf - 1) < 5 / std::sqrt(m_lf));
    CHECK(std::abs(l.lf_half - 1) < 5 / std::sqrt(m_lf / 4));
    // Energy of n_m random pixels: expectation 1 by construction; the pair sum has relative sd
    // ~ sqrt(2 sum G^2 / (n_m rho S'^2)) <= 1.2 % at g = 0.1 (sum G^2 = pi sigma^2,
    // S' = 2 pi sigma^2 - 1); 5 sigma.
    CHECK(std::abs(l.vc_energy - 1) < 0.06);
    // Each minority pixel has 8 neighbours, each minority with probability ~rho: adjacency
    // 1 - (1 - rho)^8; binomial sd <= 0.006 at 6554 pixels, 5 sigma.
    CHECK(std::abs(l.adjacent_fraction - (1 - std::pow(1 - g, 8))) < 0.03);
    // More than 1 % of random pixels touch a neighbour, so the 1st percentile is distance 1.
    CHECK(l.rho_p01 == Approx(1 / std::sqrt(2 / (std::sqrt(3.0) * g))).epsilon(1e-6));
    // A random pattern is stationary on the torus: the seam line is like any other. Close
    // pairs crossing one line per axis: >= ~230 (Poisson); sd of the ratio ~0.05; 5 sigma.
    CHECK(std::abs(l.seam - 1) < 0.25);
    // In 2D the 8 neighbours are the offsets within sqrt(2).
    CHECK(l.touching == l.adjacent_fraction);
    // Every ring's mean is about 1 with sd sqrt(2 / count) <= sqrt(2 / 64) = 0.18: the
    // largest of the ~118 rings lies above 1 (all below has probability ~2^-118) and below
    // 1 + 5 sd of the smallest ring.
    CHECK(l.ring_peak > 1.0);
    CHECK(l.ring_peak < 1 + 5 * std::sqrt(2.0 / 64));
  }
  // The values as a signal: ~pi 32^2 = 3217 frequencies below 1/8, half of them independent
  // exponentials of mean N / (N - 1): sd 0.025; 5 sigma.
  CHECK(std::abs(m.grey_low_band - 1) < 5 * std::sqrt(2.0 / 3217));
  // A 2x2 window of a random half-density pattern is one of the 2 checkerboards of 16 with
  // probability 1/8; the 65536 windows overlap 8 others each, so their count's variance is at
  // most 9 times the binomial one: sd <= 3 sqrt(p (1 - p) / N) = 0.0039; 5 sigma.
  CHECK(std::abs(m.checkerboard - 0.125) < 5 * 3 * std::sqrt(0.125 * 0.875 / double(n)));
}

// A Bayer (ordered-dither) matrix of side 2^bits, values 0 .. 4^bits - 1.
std::vector<double> bayer(int bits) {
  std::vector<double> m{0};
  for (int b = 0, side = 1; b < bits; ++b, side *= 2) {
    std::vector<double> next(4 * m.size());
    const int offsets[2][2] = {{0, 2}, {3, 1}};  // [y][x]
    for (int y = 0; y < 2 * side; ++y)
      for (int x = 0; x < 2 * side; ++x)
        next[y * 2 * side + x] = 4 * m[(y % side) * side + x % side] + offsets[y / side][x / side];
    m = std::move(next);
  }
  return m;
}

TEST_CASE("known answers: Bayer matrices, a sawtooth, stripes, a checkerboard", "[mask]") {
  // A 16x16 Bayer matrix: a permutation whose f = 0.5 level is a perfect checkerboard.
  Mask b16;
  b16.size = {16, 16, 1};
  b16.levels = 256;
  b16.values = bayer(4);
  const MaskMetrics m16 = analyze_mask(b16, MaskOptions{{0.5}, 1.5, false});
  CHECK(m16.permutation);
  CHECK(m16.checkerboard == 1.0);
  // An 8x8 Bayer matrix tiled 4 x 4 times: period 8 on a 32-pixel torus puts all its power
  // on frequencies that are multiples of 4 / 32 = 1/8 per axis, none of them below 1/8.
  Mask tiled;
  tiled.size = {32, 32, 1};
  tiled.levels = 64;
  const std::vector<double> b8 = bayer(3);
  for (std::size_t y = 0; y < 32; ++y)
    for (std::size_t x = 0; x < 32; ++x) tiled.values.push_back(b8[(y % 8) * 8 + x % 8]);
  const MaskMetrics mt = analyze_mask(tiled, MaskOptions{{0.5}, 1.5, false});
  CHECK_FALSE(mt.permutation);
  CHECK(mt.grey_low_band < 1e-25);
  CHECK(mt.checkerboard == 1.0);

  // A sawtooth v = x / W on a W x W float mask: sum_x x w^x = W / (w - 1) for w = e^(-2 pi i
  // k / W), so |V(k, 0)|^2 = W^2 / (4 sin^2(pi k / W)) (the rows add up W times, over W for
  // the values' scale) and 0 where k_y != 0; the variance of x / W is (W^2 - 1) / (12 W^2).
  const std::size_t w = 64;
  Mask saw;
  saw.size = {w, w, 1};
  for (std::size_t y = 0; y < w; ++y)
    for (std::size_t x = 0; x < w; ++x) saw.values.push_back(double(x) / double(w));
  double sum = 0, count = 0;
  for (long ky = -31; ky <= 32; ++ky)
    for (long kx = -31; kx <= 32; ++kx) {
      if ((kx == 0 && ky == 0) || 64 * (kx * kx + ky * ky) >= long(w * w)) continue;
      count += 1;
      if (ky == 0) {
        const double s = std::sin(kPi * double(kx) / double(w));
        sum += double(w * w) / (4 * s * s) / (double(w * w) * (double(w * w) - 1) / (12.0 * w * w));
      }
    }
  CHECK(grey_low_band(saw) == Approx(sum / count).epsilon(1e-9));

  // Vertical stripes two on, two off, at 64x64: b - 1/2 = +-1/2 with period 4 has, per row, the
  // transform (1 - i) W / 4 at k_x = 16 and its conjugate at -16, nothing else; so P is
  // |(1 - i) 64 * 64 / 4|^2 / (N / 4) = N / 2 at (+-16, 0) and 0 elsewhere. The ring peak is
  // ring 16 (|k| 64 rounds to 16): 2 (N / 2) over the frequencies of that ring, at 16 / 64.
  std::vector<std::uint8_t> stripes;
  for (std::size_t y = 0; y < w; ++y)
    for (std::size_t x = 0; x < w; ++x) stripes.push_back(x % 4 < 2);
  double ring16 = 0;
  for (long ky = -31; ky <= 32; ++ky)
    for (long kx = -31; kx <= 32; ++kx) {
      const double r = std::sqrt(double(kx * kx + ky * ky));
      ring16 += r >= 15.5 && r < 16.5;
    }
  REQUIRE(ring16 >= double(kMinRingFrequencies));
  const MaskLevel ls = pattern_metrics({w, w, 1}, stripes, 1.5, false);
  CHECK(ls.ring_peak == Approx(double(w * w) / ring16).epsilon(1e-9));
  CHECK(ls.ring_peak_frequency == 0.25);
  CHECK(checkerboard_fraction({w, w, 1}, stripes) == 0.0);

  // A hand-counted 4x4 pattern: rows 1100 / 0011 repeated. The windows starting at x = 1 and
  // x = 3 are checkerboards in every row (1 0 / 0 1 and 0 1 / 1 0), the others start with two
  // equal pixels: 8 of 16. In 3D every z slice's windows count: two slices, one of them blank.
  const std::vector<std::uint8_t> hand{1, 1, 0, 0, 0, 0, 1, 1, 1, 1, 0, 0, 0, 0, 1, 1};
  CHECK(checkerboard_fraction({4, 4, 1}, hand) == 0.5);
  std::vector<std::uint8_t> two = hand;
  two.resize(32, 0);
  CHECK(checkerboard_fraction({4, 4, 2}, two) == 0.25);
}

TEST_CASE("touching counts the 26 neighbours in 3D", "[mask]") {
  // Ranks 0 and 1 at (0,0,0) and (1,1,1) of a 4x4x4 permutation: at f = 2/64 they are the
  // minority, sqrt(3) apart: they touch (26-neighbourhood) but are not within sqrt(2).
  Mask mask;
  mask.size = {4, 4, 4};
  mask.levels = 64;
  mask.values.resize(64);
  std::iota(mask.values.begin(), mask.values.end(), 0.0);
  std::swap(mask.values[1], mask.values[(1 * 4 + 1) * 4 + 1]);
  const MaskMetrics m = analyze_mask(mask, MaskOptions{{2.0 / 64}, 1.5, false});
  REQUIRE(m.levels[0].on == 2);
  CHECK(m.levels[0].touching == 1.0);
  CHECK(m.levels[0].adjacent_fraction == 0.0);
}

TEST_CASE("a mask that does not tile shows it in the seam statistic", "[mask]") {
  // A random pattern with a 3-pixel empty band along the wrap lines (as a sampler that does
  // not see across the tile's edge would leave): pairs across the seam are rare.
  const std::size_t side = 128;
  Mask mask;
  mask.size = {side, side, 1};
  mask.values = permutation(side * side, 77);
  for (double& v : mask.values) v = (v + 0.5) / double(side * side);
  for (std::size_t y = 0; y < side; ++y)
    for (std::size_t x = 0; x < side; ++x)
      if (x >= side - 3 || y >= side - 3) mask.values[y * side + x] = 0.999;
  MaskOptions opt;
  opt.levels = {0.1};
  const MaskMetrics m = analyze_mask(mask, opt);
  CHECK(m.levels[0].seam < 0.5);
}

TEST_CASE("flatness and permutation of non-flat masks", "[mask]") {
  Mask mask;
  mask.size = {4, 4, 1};
  mask.levels = 256;
  mask.values.assign(16, 0);  // all zero: 100 % of the values in the first of 256 levels
  const MaskMetrics m = analyze_mask(mask, MaskOptions{{0.5}, 1.5, false});
  CHECK_FALSE(m.permutation);
  CHECK(m.flat == Approx(1 - 1.0 / 256));
  CHECK(std::isnan(m.levels[0].lf));  // every pixel on: no pattern
}

TEST_CASE("masks are read through OpenImageIO (8 and 16 bit PNG - EXR - slices - atlas)",
          "[mask]") {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("pdsanalyze_test_images-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  auto write = [](const fs::path& path, std::size_t w, std::size_t h, std::uint64_t levels,
                  const std::vector<double>& values) {
    Mask m;
    m.size = {w, h, 1};
    m.levels = levels;
    m.values = values;
    write_mask(path.string(), m);
  };
  const std::size_t w = 16, h = 8;
  const auto perm = permutation(w * h, 3);
  std::vector<double> v16(w * h), v8(w * h), vf(w * h);
  for (std::size_t i = 0; i < w * h; ++i) {
    v16[i] = perm[i] * 500;
    v8[i] = perm[i];
    vf[i] = static_cast<float>(perm[i] / 128.0);
  }
  write(dir / "m16.png", w, h, 65536, v16);
  write(dir / "m8.png", w, h, 256, v8);
  write(dir / "mf.exr", w, h, 0, vf);
  const Mask a = read_mask((dir / "m16.png").string());
  CHECK(a.size == std::array<std::size_t, 3>{16, 8, 1});
  CHECK(a.levels == 65536);
  CHECK(a.values[5] == v16[5]);
  const Mask b = read_mask((dir / "m8.png").string());
  CHECK(b.levels == 256);
  CHECK(b.values[77] == v8[77]);
  const Mask c = read_mask((dir / "mf.exr").string());
  CHECK(c.levels == 0);
  CHECK(c.values[9] == vf[9]);
  // An atlas of 8 slices of 4x4 in ceil(sqrt 8) = 3 columns and 3 rows: a 12 x 12 image.
  std::vector<double> atlas(12 * 12, 0);
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 4; ++y)
      for (int x = 0; x < 4; ++x)
        atlas[((z / 3) * 4 + y) * 12 + (z % 3) * 4 + x] = z * 100 + y * 4 + x;
  write(dir / "atlas.png", 12, 12, 65536, atlas);
  const Mask d = read_mask((dir / "atlas.png").string(), 8);
  CHECK(d.size == std::array<std::size_t, 3>{4, 4, 8});
  CHECK(d.values[(5 * 4 + 2) * 4 + 3] == 5 * 100 + 2 * 4 + 3);
  // Slices vol_000.png, vol_001.png: read until the next is missing.
  for (int z = 0; z < 2; ++z) {
    char name[32];
    std::snprintf(name, sizeof name, "vol_%03d.png", z);
    write(dir / name, w, h, 65536, v16);
  }
  const Mask e = read_mask((dir / "vol_%03d.png").string());
  CHECK(e.size == std::array<std::size_t, 3>{16, 8, 2});
  // Slices and an atlas depth together are refused, not read at the slices' depth (2 here;
  // fuzz_mask_image found the depth ignored).
  CHECK_THROWS_MATCHES(
      read_mask((dir / "vol_%03d.png").string(), 4), pdsgen::Error,
      pdsgen_test::ErrorIs(pdsgen::ErrorCode::invalid_argument, {"input"},
                           (dir / "vol_%03d.png").string() + ": names slices; an atlas depth (4)"));
  CHECK_THROWS_WITH(read_mask((dir / "missing.png").string()), Catch::Contains("missing.png"));
  // 3D metrics run on the volume: (v + 0.5) / 65536 < 300 / 65536 holds for slices 0-2.
  const MaskMetrics m3 = analyze_mask(d, MaskOptions{{300.0 / 65536}, 1.5, false});
  CHECK(m3.levels[0].on == 48);
  CHECK(std::isfinite(m3.levels[0].lf));
  fs::remove_all(dir);
}

TEST_CASE("random permutation volume is white noise in 3D", "[mask]") {
  const std::size_t side = 32, n = side * side * side;
  Mask mask;
  mask.size = {side, side, side};
  mask.levels = 0;
  mask.values = permutation(n, 31);
  for (double& v : mask.values) v = (v + 0.5) / double(n);
  MaskOptions opt;
  opt.levels = {0.1, 0.5};
  const MaskMetrics m = analyze_mask(mask, opt);
  CHECK(m.permutation);
  CHECK(m.flat <= 0.5 / double(n) + 1e-15);  // values (r + 1/2) / N: KS distance 1 / (2N)
  for (const MaskLevel& l : m.levels) {
    INFO("level " << l.level);
    // f_g = g^(1/3) in 3D: the ball |k| < f_g holds 4/3 pi g N frequencies, half of them
    // independent (>= 6860 at g = 0.1: sd 0.012); 5 sigma.
    const double g = std::min(l.fraction, 1 - l.fraction);
    CHECK(std::abs(l.lf - 1) < 5 / std::sqrt(2.0 / 3 * kPi * g * double(n)));
    CHECK(std::abs(l.vc_energy - 1) < 0.06);
    // 18 neighbours within sqrt(2) in 3D, 26 touching.
    CHECK(std::abs(l.adjacent_fraction - (1 - std::pow(1 - g, 18))) < 0.03);
    CHECK(std::abs(l.touching - (1 - std::pow(1 - g, 26))) < 0.03);
    CHECK(std::abs(l.seam - 1) < 0.25);
  }
}
