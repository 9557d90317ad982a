// Point-set metrics: everything in PointMetrics except the largest empty ball (voronoi.cpp).
#include "metrics_points.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <pdsgen/error.h>
#include <pdsgen/sampler.h>

#include "fft.h"
#include "pdsgen/constants.h"
#include "point_tree.h"

namespace pdsgen::analyze {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

}  // namespace

// Bessel J0 by Abramowitz & Stegun 9.4.1 (|x| <= 3, error < 5e-8) and 9.4.3 (|x| > 3, error
// < 1e-7): the Hankel transform below evaluates it ~1e6 times, where std::cyl_bessel_j costs
// about a second.
double bessel_j0(double x) {
  x = std::abs(x);
  if (x <= 3.0) {
    const double y = (x / 3.0) * (x / 3.0);
    return 1.0 + y * (-2.2499997 +
                      y * (1.2656208 +
                           y * (-0.3163866 + y * (0.0444479 + y * (-0.0039444 + y * 0.00021)))));
  }
  const double y = 3.0 / x;
  const double f0 =
      0.79788456 +
      y * (-0.00000077 +
           y * (-0.00552740 +
                y * (-0.00009512 + y * (0.00137237 + y * (-0.00072805 + y * 0.00014476)))));
  const double theta0 =
      x - 0.78539816 +
      y * (-0.04166397 +
           y * (-0.00003954 +
                y * (0.00262573 + y * (-0.00054125 + y * (-0.00029333 + y * 0.00013558)))));
  return f0 * std::cos(theta0) / std::sqrt(x);
}

namespace {

// Counts ordered pairs (i, image of j), j != i, closer than r_max into `bins` bins of width
// r_max / bins, for the centres i = 0, stride, 2 stride, ...; also counts pairs closer than
// `close` (over all centres only when stride == 1).
struct PairCounts {
  std::vector<double> counts;
  std::size_t centres = 0;
  std::size_t close = 0;
};

// Dual-tree counting: a pair of subtrees whose distances all fall in one bin (and all on one
// side of `close`) is counted whole, so the work stays near O(n log n) even for a cluster or a
// stack of coincident points, whose pairs number n^2. Every other pair is measured one by one
// exactly as a plain double loop would, and the whole-node rule only applies with a margin far
// above rounding, so the counts are exact and equal that loop's.
class PairCounter {
 public:
  PairCounter(const detail::PointTree& tree, double r_max, int bins, std::size_t stride,
              double close, PairCounts& out)
      : tree_(tree),
        d_(tree.dimension()),
        r_max_(r_max),
        bins_(bins),
        stride_(stride),
        close_(close),
        out_(out) {
    const auto& items = tree.items();
    centre_prefix_.assign(items.size() + 1, 0);
    for (std::size_t k = 0; k < items.size(); ++k)
      centre_prefix_[k + 1] = centre_prefix_[k] + (items[k] % stride == 0 ? 1 : 0);
  }

  void count(const detail::Vec3& shift) { pair(tree_.root(), tree_.root(), shift); }

 private:
  static constexpr double kMargin = 1e-9;

  std::size_t centres(std::uint32_t begin, std::uint32_t end) const {
    return begin < end ? centre_prefix_[end] - centre_prefix_[begin] : 0;
  }

  void pair(std::int32_t ka, std::int32_t kb, const detail::Vec3& shift) {
    const detail::PointTree::Node &a = tree_.node(ka), &b = tree_.node(kb);
    const std::size_t ca = centres(a.begin, a.end);
    if (ca == 0) return;
    double near2 = 0, far2 = 0, size_a = 0, size_b = 0;
    for (int x = 0; x < d_; ++x) {
      const double lo = b.lo[x] + shift[x], hi = b.hi[x] + shift[x];
      const double gap = std::max({0.0, lo - a.hi[x], a.lo[x] - hi});
      const double span = std::max(hi - a.lo[x], a.hi[x] - lo);
      near2 += gap * gap;
      far2 += span * span;
      size_a += a.hi[x] - a.lo[x];
      size_b += b.hi[x] - b.lo[x];
    }
    const double near = std::sqrt(near2) * (1 - kMargin), far = std::sqrt(far2) * (1 + kMargin);
    if (near >= r_max_ && near >= close_) return;
    const bool all_close = far < close_, none_close = near >= close_;
    const double t_near = near / r_max_ * bins_, t_far = far / r_max_ * bins_;
    if (far < r_max_ && (all_close || none_close) && std::floor(t_near) == std::floor(t_far)) {
      // Every (centre i of a, j of b) pair, less the point's own images (j == i).
      const std::size_t own = centres(std::max(a.begin, b.begin), std::min(a.end, b.end));
      const std::size_t pairs = ca * (b.end - b.begin) - own;
      out_.counts[std::min(bins_ - 1, static_cast<int>(t_near))] += static_cast<double>(pairs);
      if (all_close) out_.close += pairs;
      return;
    }
    if (a.leaf() && b.leaf()) {
      leaves(a, b, shift);
    } else if (b.leaf() || (!a.leaf() && size_a >= size_b)) {
      pair(a.left, kb, shift);
      pair(a.right, kb, shift);
    } else {
      pair(ka, b.left, shift);
      pair(ka, b.right, shift);
    }
  }

  void leaves(const detail::PointTree::Node& a, const detail::PointTree::Node& b,
              const detail::Vec3& shift) {
    const double r_max2 = r_max_ * r_max_, close2 = close_ * close_;
    for (std::uint32_t k = a.begin; k < a.end; ++k) {
      const std::uint32_t i = tree_.items()[k];
      if (i % stride_ != 0) continue;
      const double* p = tree_.point(i);
      for (std::uint32_t l = b.begin; l < b.end; ++l) {
        const std::uint32_t j = tree_.items()[l];
        if (j == i) continue;  // the point and its own images
        const double* q = tree_.point(j);
        double r2 = 0;
        for (int x = 0; x < d_; ++x) {
          const double u = (q[x] + shift[x]) - p[x];
          r2 += u * u;
        }
        // sqrt, not a comparison of squares: R is often the measured minimum distance, itself a
        // rounded sqrt, and its own pair must not count as closer than R.
        if (r2 <= close2 * 1.000001 && std::sqrt(r2) < close_) ++out_.close;
        if (r2 >= r_max2) continue;
        const int bin = std::min(bins_ - 1, static_cast<int>(std::sqrt(r2) / r_max_ * bins_));
        out_.counts[bin] += 1.0;
      }
    }
  }

  const detail::PointTree& tree_;
  int d_;
  double r_max_;
  int bins_;
  std::size_t stride_;
  double close_;
  PairCounts& out_;
  std::vector<std::size_t> centre_prefix_;
};

PairCounts count_pairs(const detail::PointTree& tree, const detail::Vec3& extent, double r_max,
                       int bins, std::size_t stride, double close) {
  PairCounts out;
  out.counts.assign(bins, 0.0);
  const std::size_t n = tree.items().size();
  out.centres = (n + stride - 1) / stride;
  PairCounter counter(tree, r_max, bins, stride, close, out);
  for (const detail::Vec3& shift :
       detail::image_shifts(tree.dimension(), extent, std::max(r_max, close)))
    counter.count(shift);
  return out;
}

// g(r) from pair counts: observed / expected for a uniform set of the same size.
std::vector<double> pair_correlation(const PairCounts& pc, int d, double r_max, double density) {
  const int bins = static_cast<int>(pc.counts.size());
  std::vector<double> g(bins);
  for (int b = 0; b < bins; ++b) {
    const double r0 = r_max * b / bins, r1 = r_max * (b + 1) / bins;
    const double shell = ball_volume(d, r1) - ball_volume(d, r0);
    g[b] = pc.counts[b] / (static_cast<double>(pc.centres) * density * shell);
  }
  return g;
}

void periodogram(const Points& pts, const PointOptions& opt, double spacing, PointMetrics& m) {
  const int d = pts.dimension;
  const double n = static_cast<double>(pts.size());
  double f_max = opt.max_frequency / spacing;
  std::array<int, 3> half{0, 0, 0};
  auto modes_for = [&](double f) {
    for (int a = 0; a < 3; ++a)
      half[a] = a < d ? static_cast<int>(std::floor(f * pts.extent[a])) : 0;
  };
  modes_for(f_max);
  double terms = n;
  for (int a = 0; a < d; ++a) terms *= 2.0 * half[a] + 1.0;
  bool direct = opt.method == SpectrumMethod::direct ||
                (opt.method == SpectrumMethod::automatic && terms <= kDirectBudget);
  if (direct && terms > kDirectLimit)
    throw Error(ErrorCode::invalid_argument, "method",
                "direct would sum " + std::to_string(static_cast<long long>(terms)) +
                    " point-frequency terms, more than the " +
                    std::to_string(static_cast<long long>(kDirectLimit)) +
                    " allowed; use --spectrum fft or a lower --max-frequency");
  if (!direct) {
    // Lower the range until the NUFFT grid fits the memory budget.
    while (nufft_bytes(d, half) > opt.max_spectrum_bytes && f_max * spacing > 0.25) {
      f_max *= 0.9;
      modes_for(f_max);
    }
  }
  m.spectrum_method = direct ? "direct" : "fft";
  m.spectrum_max_frequency = f_max;
  m.half_modes = half;
  const std::vector<Complex> f =
      direct ? direct_type1(d, pts.positions, pts.extent, half)
             : nufft_type1(d, pts.positions, pts.extent, half, d == 2 ? 8 : 6);
  m.periodogram.resize(f.size());
  for (std::size_t i = 0; i < f.size(); ++i) m.periodogram[i] = std::norm(f[i]) / n;

  // Radial bins two frequency steps wide (psa's choice), DC excluded.
  double min_extent = pts.extent[0];
  for (int a = 1; a < d; ++a) min_extent = std::min(min_extent, pts.extent[a]);
  const double width = 2.0 / min_extent;
  const int bins = std::max(1, static_cast<int>(std::ceil(f_max / width)));
  std::vector<double> sum(bins, 0.0), sum2(bins, 0.0), count(bins, 0.0);
  const double low = 0.25 / m.radius;
  double low_sum = 0, low_count = 0;
  const std::array<std::size_t, 3> size{2 * static_cast<std::size_t>(half[0]) + 1,
                                        2 * static_cast<std::size_t>(half[1]) + 1,
                                        2 * static_cast<std::size_t>(half[2]) + 1};
  for (std::size_t i2 = 0; i2 < size[2]; ++i2)
    for (std::size_t i1 = 0; i1 < size[1]; ++i1)
      for (std::size_t i0 = 0; i0 < size[0]; ++i0) {
        const std::size_t idx = (i2 * size[1] + i1) * size[0] + i0;
        const double fx = (static_cast<double>(i0) - half[0]) / pts.extent[0];
        const double fy = (static_cast<double>(i1) - half[1]) / pts.extent[1];
        const double fz = d == 3 ? (static_cast<double>(i2) - half[2]) / pts.extent[2] : 0.0;
        const double r = std::sqrt(fx * fx + fy * fy + fz * fz);
        if (r == 0) {
          m.periodogram[idx] = 0.0;  // the DC term is N, not a property of the pattern
          continue;
        }
        const double p = m.periodogram[idx];
        if (r < low) {
          low_sum += p;
          low_count += 1;
        }
        if (r > f_max) continue;
        const int b = std::min(bins - 1, static_cast<int>(r / width));
        sum[b] += p;
        sum2[b] += p * p;
        count[b] += 1;
      }
  m.spectrum_low = low_count > 0 ? low_sum / low_count : kNaN;
  m.spectrum_frequency.resize(bins);
  m.spectrum_power.resize(bins);
  m.spectrum_anisotropy.resize(bins);
  m.spectrum_peak = 0;
  double ani_sum = 0, ani_count = 0;
  for (int b = 0; b < bins; ++b) {
    m.spectrum_frequency[b] = (b + 0.5) * width;
    const double mean = count[b] > 0 ? sum[b] / count[b] : kNaN;
    m.spectrum_power[b] = mean;
    if (count[b] > 0 && mean > m.spectrum_peak) {
      m.spectrum_peak = mean;
      m.spectrum_peak_frequency = m.spectrum_frequency[b];
    }
    // psa's anisotropy: the variance within the ring over the squared ring mean, in dB; an
    // isotropic pattern's single periodogram is exponentially distributed in a ring: 0 dB.
    double ani = kNaN;
    if (count[b] > 1 && mean > 0) {
      const double var = std::max(0.0, (sum2[b] - count[b] * mean * mean) / (count[b] - 1));
      ani = 10.0 * std::log10(std::max(var / (mean * mean), 1e-10));
    }
    m.spectrum_anisotropy[b] = ani;
    if (count[b] >= 16 && std::isfinite(ani)) {
      ani_sum += ani;
      ani_count += 1;
    }
  }
  m.anisotropy = ani_count > 0 ? ani_sum / ani_count : kNaN;

  // psa's effective Nyquist frequency: with C(nu) the mean power over the disk |f| <= nu,
  // take the first nu above the regular grid's Nyquist frequency 1/(2a) where C > 0.5, walk
  // back to the last nu where C < 0.1, and report nu / 2 relative to 1/(2a), i.e. nu * a.
  std::vector<double> cumulative(bins);
  double cs = 0, cc = 0;
  for (int b = 0; b < bins; ++b) {
    cs += sum[b];
    cc += count[b];
    cumulative[b] = cc > 0 ? cs / cc : 0.0;
  }
  m.effective_nyquist = 0;
  const int first = std::min(bins - 1, static_cast<int>(0.5 / spacing / width));
  for (int b = first; b < bins; ++b) {
    if (cumulative[b] <= 0.5) continue;
    for (int j = b; j >= 0; --j) {
      if (cc > 0 && cumulative[j] < 0.1) {
        m.effective_nyquist = (j + 1) * width * spacing;  // upper edge of bin j
        break;
      }
    }
    break;
  }
}

// psa's oscillation metric Omega on the radial spectrum derived from g(r) (as psa does for this
// statistic, which needs frequencies far beyond the periodogram's range): nu_o is the first
// frequency where the spectrum reaches 0.98, and Omega = 10 * RMS(P - 1) over the annulus
// (shell in 3D) nu_o .. nu_o + 10 / (2a), weighted by area (volume).
double oscillations(const detail::PointTree& tree, const detail::Vec3& extent, int d, double volume,
                    double spacing) {
  const double n = static_cast<double>(tree.items().size());
  double min_extent = extent[0];
  for (int a = 1; a < d; ++a) min_extent = std::min(min_extent, extent[a]);
  // psa windows g(r) with a Blackman window 0.2 .. 0.5 of half its unit torus wide, which for
  // its usual 4096 points is 6.4 a .. 16 a; the same windows in units of a here. 3D: 8 a.
  const double r_max = std::min(0.5 * min_extent, (d == 2 ? 16.0 : 8.0) * spacing);
  const int bins = static_cast<int>(std::ceil(r_max / spacing * 64));
  const double per_centre = n / volume * ball_volume(d, r_max);
  const auto stride = static_cast<std::size_t>(std::max(1.0, std::ceil(n * per_centre / 3e7)));
  const PairCounts pc = count_pairs(tree, extent, r_max, bins, stride, 0.0);
  const double density = (n - 1) / volume;
  const std::vector<double> g = pair_correlation(pc, d, r_max, density);
  const double dr = r_max / bins;

  const double step = 0.02 / spacing;
  const double nu_end = 8.0 / spacing;
  std::vector<double> nu, power;
  for (double v = 0; v <= nu_end; v += step) {
    const double window =
        std::min(r_max, (d == 2 ? 32.0 : 16.0) * spacing * std::clamp(4.0 * v * spacing, 0.2, 0.5));
    double acc = 0;
    for (int b = 0; b < bins; ++b) {
      const double r = (b + 0.5) * dr;
      if (r > window) break;
      const double w =
          0.42 + 0.5 * std::cos(kPi * r / window) + 0.08 * std::cos(2 * kPi * r / window);
      const double x = 2 * kPi * v * r;
      const double kernel =
          d == 2 ? bessel_j0(x) * 2 * kPi * r : (x > 0 ? std::sin(x) / x : 1.0) * 4 * kPi * r * r;
      acc += (g[b] - 1.0) * kernel * w * dr;
    }
    nu.push_back(v);
    power.push_back(std::abs(1.0 + density * acc));
  }
  std::size_t start = 0;
  double running = 0;
  for (std::size_t i = 0; i < power.size() && running < 0.98; ++i) {
    if (power[i] > running) {
      running = power[i];
      start = i;
    }
  }
  const double x0 = nu[start], x1 = x0 + 5.0 / spacing;
  double acc = 0;
  for (std::size_t i = start; i < nu.size() && nu[i] <= x1; ++i) {
    const double dev = power[i] - 1.0;
    acc += dev * dev * (d == 2 ? 2 * kPi * nu[i] : 4 * kPi * nu[i] * nu[i]) * step;
  }
  const double measure =
      d == 2 ? kPi * (x1 * x1 - x0 * x0) : 4.0 / 3.0 * kPi * (x1 * x1 * x1 - x0 * x0 * x0);
  return 10.0 * std::sqrt(acc / measure);
}

}  // namespace

PointMetrics analyze_points(const Points& pts, const PointOptions& opt) {
  const int d = pts.dimension;
  if (d != 2 && d != 3)
    throw Error(ErrorCode::invalid_argument, "dimension", "dimension must be 2 or 3");
  for (int a = 0; a < d; ++a)
    if (!(pts.extent[a] > 0) || !std::isfinite(pts.extent[a]))
      throw Error(ErrorCode::invalid_argument, "extent",
                  "tile extents must be positive and finite");
  if (pts.size() < 2)
    throw Error(ErrorCode::invalid_argument, "points", "need at least two points");
  if (!(opt.max_frequency > 0 && opt.max_frequency <= kMaxFrequency))
    throw Error(ErrorCode::invalid_argument, "max_frequency",
                "max_frequency must be above 0 and at most 64");
  for (const double x : pts.positions)
    if (!std::isfinite(x))
      throw Error(ErrorCode::invalid_argument, "points", "a coordinate is not finite");
  double tile_volume = 1.0;
  for (int a = 0; a < d; ++a) tile_volume *= pts.extent[a];
  if (!std::isfinite(tile_volume))
    throw Error(ErrorCode::invalid_argument, "extent", "the tile's volume overflows a double");
  if (pts.size() >= 64) {
    for (int a = 0; a < d; ++a) {
      double low = pts.positions[a], high = low;
      for (std::size_t i = 0; i < pts.size(); ++i) {
        low = std::min(low, pts.positions[i * d + a]);
        high = std::max(high, pts.positions[i * d + a]);
      }
      if (high - low < 0.5 * pts.extent[a]) {
        char text[256];
        std::snprintf(text, sizeof text,
                      "the points span only %.3g to %.3g along %c, less than half the tile "
                      "(%.6g): the tile does not fit them (coordinates in [0, 1] need "
                      "--normalized)",
                      low, high, "xyz"[a], pts.extent[a]);
        throw Error(ErrorCode::invalid_argument, "extent", text);
      }
    }
  }

  PointMetrics m;
  m.dimension = d;
  m.extent = pts.extent;
  m.points = pts.size();
  const double n = static_cast<double>(m.points);
  double volume = 1.0;
  for (int a = 0; a < d; ++a) volume *= pts.extent[a];
  const double spacing = std::pow(volume / n, 1.0 / d);

  std::vector<double> nearest;
  m.largest_empty_ball =
      largest_empty_ball(pts, &m.largest_empty_ball_center, &nearest, &m.voronoi_volume);
  m.min_distance = *std::min_element(nearest.begin(), nearest.end());
  m.radius = opt.radius > 0 ? opt.radius : m.min_distance;
  if (!(m.radius > 0))
    throw Error(ErrorCode::invalid_argument, "radius",
                "the minimum distance is 0 (coincident points): give the radius explicitly");
  // Rounding of the stored coordinates: a distance may be off by up to twice the error per axis.
  const double slack = 2 * std::sqrt(static_cast<double>(d)) * opt.coordinate_error;
  // A hole whose radius equals R to within rounding is room for one more point at distance R.
  m.maximal = m.largest_empty_ball < (m.radius + slack) * (1.0 - 1e-10);
  m.coverage = n * ball_volume(d, 0.5 * m.radius) / volume;
  m.coverage_vs_saturation = m.coverage / (d == 2 ? kSaturationCoverage2d : kSaturationCoverage3d);
  // Nearest-neighbour distance of the densest packing at this density: hexagonal (2D,
  // Lagae & Dutre 2008) or face-centred cubic (3D).
  const double d_dense = d == 2 ? std::sqrt(2.0 / (std::sqrt(3.0) * n / volume))
                                : std::cbrt(std::sqrt(2.0) * volume / n);
  m.normalized_radius = m.radius / d_dense;

  const std::vector<double> wrapped = detail::wrap_positions(d, pts.extent, pts.positions);
  std::vector<std::uint32_t> all(pts.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = static_cast<std::uint32_t>(i);
  const detail::PointTree tree(d, wrapped, std::move(all));
  const double r_pair = 3.0 * m.radius;
  const int bins = 3 * opt.pair_bins_per_radius;
  const PairCounts pc = count_pairs(tree, pts.extent, r_pair, bins, 1, m.radius - slack);
  m.close_pairs = pc.close / 2;
  m.pair_g = pair_correlation(pc, d, r_pair, (n - 1) / volume);
  m.pair_r.resize(bins);
  for (int b = 0; b < bins; ++b) m.pair_r[b] = (b + 0.5) * r_pair / bins;

  periodogram(pts, opt, spacing, m);
  m.oscillations = oscillations(tree, pts.extent, d, volume, spacing);
  return m;
}

}  // namespace pdsgen::analyze
