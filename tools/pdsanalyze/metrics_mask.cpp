// Mask metrics (metrics_mask.h). The periodogram and the void-and-cluster energy both come from
// one FFT of the pattern per level (Parseval turns the Gaussian pair sum into a sum over
// frequencies); the spatial statistics scan each minority pixel's neighbourhood.
#include "metrics_mask.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <pdsgen/error.h>

#include "fft.h"

namespace pdsgen::analyze {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using Size = std::array<std::size_t, 3>;
using Offset = std::array<long, 3>;

// The smallest extent of the axes in use (a 2D mask has size[2] == 1).
std::size_t smallest_extent(const Size& size) {
  return size[2] > 1 ? std::min({size[0], size[1], size[2]}) : std::min(size[0], size[1]);
}

long signed_index(std::size_t k, std::size_t n) {
  return k <= n / 2 ? static_cast<long>(k) : static_cast<long>(k) - static_cast<long>(n);
}

// The transform of the periodic Gaussian G(d) = exp(-|d|^2 / (2 sigma^2)), d the minimum
// image per axis; real because G is even.
std::vector<double> gaussian_spectrum(const Size& size, double sigma) {
  std::vector<Complex> g(size[0] * size[1] * size[2]);
  for (std::size_t z = 0; z < size[2]; ++z)
    for (std::size_t y = 0; y < size[1]; ++y)
      for (std::size_t x = 0; x < size[0]; ++x) {
        const double dx = static_cast<double>(signed_index(x, size[0]));
        const double dy = static_cast<double>(signed_index(y, size[1]));
        const double dz = static_cast<double>(signed_index(z, size[2]));
        g[(z * size[1] + y) * size[0] + x] =
            std::exp(-(dx * dx + dy * dy + dz * dz) / (2 * sigma * sigma));
      }
  fft_nd(g, size, false);
  std::vector<double> out(g.size());
  for (std::size_t i = 0; i < g.size(); ++i) out[i] = g[i].real();
  return out;
}

// Offsets 0 < |d| <= radius with |d_a| < n_a / 2 (each neighbour reached once), sorted by
// length; 2D masks get d_z = 0.
std::vector<std::pair<double, Offset>> offsets_within(const Size& size, double radius) {
  std::vector<std::pair<double, Offset>> out;
  const long r = static_cast<long>(std::ceil(radius));
  std::array<long, 3> lim{};
  for (int a = 0; a < 3; ++a) {
    const long half = static_cast<long>((size[a] - 1) / 2);  // |d| < n / 2
    lim[a] = std::min(r, half);
  }
  for (long dz = -lim[2]; dz <= lim[2]; ++dz)
    for (long dy = -lim[1]; dy <= lim[1]; ++dy)
      for (long dx = -lim[0]; dx <= lim[0]; ++dx) {
        const double len = std::sqrt(static_cast<double>(dx * dx + dy * dy + dz * dz));
        if (len > 0 && len <= radius) out.push_back({len, {dx, dy, dz}});
      }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  return out;
}

struct Lattice {
  Size size;
  std::size_t wrap(std::size_t x, std::size_t y, std::size_t z, const Offset& d) const {
    auto w = [](std::size_t c, long dc, std::size_t n) {
      long v = static_cast<long>(c) + dc;
      const long ln = static_cast<long>(n);
      v %= ln;
      if (v < 0) v += ln;
      return static_cast<std::size_t>(v);
    };
    return (w(z, d[2], size[2]) * size[1] + w(y, d[1], size[1])) * size[0] + w(x, d[0], size[0]);
  }
};

// Buffers reused from level to level: fresh 100 MB vectors cost more in page faults than the
// work done in them.
struct Workspace {
  std::vector<Complex> spectrum;
  std::vector<float> nearest;
};

MaskLevel pattern_metrics_with(const Size& size, const std::vector<std::uint8_t>& on,
                               const std::vector<double>& g_hat, bool keep_images,
                               Workspace& work) {
  const int d = size[2] > 1 ? 3 : 2;
  const std::size_t total = size[0] * size[1] * size[2];
  const double n_total = static_cast<double>(total);
  MaskLevel out;
  for (const std::uint8_t b : on) out.on += b;
  out.fraction = static_cast<double>(out.on) / n_total;
  if (keep_images) out.pattern.assign(on.begin(), on.begin() + size[0] * size[1]);
  const double g = out.fraction;
  if (out.on == 0 || out.on == total) {
    out.lf = out.lf_half = out.vc_energy = out.adjacent_fraction = out.rho_p01 = out.seam = kNaN;
    out.touching = out.ring_peak = out.ring_peak_frequency = kNaN;
    return out;
  }
  const bool minority_on = g <= 0.5;
  const std::size_t n_minority = minority_on ? out.on : total - out.on;
  const double rho = static_cast<double>(n_minority) / n_total;

  // Spectral part. P(k) = |FFT(b - g)|^2 / (N g (1 - g)); white noise gives 1 on average.
  std::vector<Complex>& spectrum = work.spectrum;
  spectrum.resize(total);
  for (std::size_t i = 0; i < total; ++i) spectrum[i] = static_cast<double>(on[i]) - g;
  fft_nd(spectrum, size, false);
  const double norm = n_total * g * (1 - g);
  // The principal frequency of a blue pattern of density g (minority density in 3D too).
  // The band 0 < |f| < f_g is tested on squares: |f|^2 < f_g^2, with f_g^2 = min(g, 1 - g)
  // exactly in 2D (so a frequency with |f|^2 == g, as on small lattices, is reliably outside).
  const double m_g = std::min(g, 1 - g);
  const double fg2 = d == 2 ? m_g : std::cbrt(m_g) * std::cbrt(m_g);
  std::array<std::vector<double>, 3> f2;
  for (int a = 0; a < 3; ++a) {
    f2[a].resize(size[a]);
    for (std::size_t k = 0; k < size[a]; ++k) {
      const double f = static_cast<double>(signed_index(k, size[a])) / static_cast<double>(size[a]);
      f2[a][k] = f * f;
    }
  }
  double lf_sum = 0, lf_n = 0, half_sum = 0, half_n = 0;
  double energy_sum = 0;  // sum over k != 0 of |M(k)|^2 G^(k)
  // Rings of the radial average: ring b holds |k| L in [b - 1/2, b + 1/2), b = 1 .. L/2.
  const double ring_scale = static_cast<double>(smallest_extent(size));
  const std::size_t rings = smallest_extent(size) / 2;
  std::vector<double> ring_sum(rings + 1, 0.0), ring_n(rings + 1, 0.0);
  if (keep_images) out.periodogram.assign(size[0] * size[1], 0.0f);
  for (std::size_t z = 0; z < size[2]; ++z)
    for (std::size_t y = 0; y < size[1]; ++y) {
      const double fyz = f2[1][y] + f2[2][z];
      const std::size_t row = (z * size[1] + y) * size[0];
      for (std::size_t x = 0; x < size[0]; ++x) {
        const std::size_t i = row + x;
        if (i == 0) continue;
        const double power2 = std::norm(spectrum[i]);
        energy_sum += power2 * g_hat[i];
        const double p = power2 / norm;
        const double ff = f2[0][x] + fyz;
        const auto ring = static_cast<std::size_t>(std::sqrt(ff) * ring_scale + 0.5);
        if (ring >= 1 && ring <= rings) {
          ring_sum[ring] += p;
          ring_n[ring] += 1;
        }
        if (ff < fg2) {
          lf_sum += p;
          lf_n += 1;
          if (4 * ff < fg2) {
            half_sum += p;
            half_n += 1;
          }
        }
        if (keep_images && z == 0) {
          const std::size_t cx = (x + size[0] / 2) % size[0], cy = (y + size[1] / 2) % size[1];
          out.periodogram[cy * size[0] + cx] = static_cast<float>(p);
        }
      }
    }
  out.lf = lf_n > 0 ? lf_sum / lf_n : kNaN;
  out.ring_peak = out.ring_peak_frequency = kNaN;
  for (std::size_t b = 1; b <= rings; ++b) {
    if (ring_n[b] < static_cast<double>(kMinRingFrequencies)) continue;
    const double mean = ring_sum[b] / ring_n[b];
    if (std::isnan(out.ring_peak) || mean > out.ring_peak) {
      out.ring_peak = mean;
      out.ring_peak_frequency = static_cast<double>(b) / ring_scale;
    }
  }
  out.lf_half = half_n > 0 ? half_sum / half_n : kNaN;
  // Void-and-cluster energy of the minority pixels m: E = sum_{p != q} m_p m_q G(p - q)
  // = (1/N) sum_k |M(k)|^2 G^(k) - n_m G(0), with |M(k)| = |FFT(b - g)(k)| for k != 0 and
  // M(0) = n_m. Its expectation for n_m pixels placed at random is n_m (n_m - 1) / (N - 1)
  // times sum_{d != 0} G(d) = G^(0) - 1.
  const double nm = static_cast<double>(n_minority);
  const double energy = (nm * nm * g_hat[0] + energy_sum) / n_total - nm;
  const double expected = nm * (nm - 1) / (n_total - 1) * (g_hat[0] - 1.0);
  out.vc_energy = expected > 0 ? energy / expected : kNaN;

  // Spatial part, over the minority pixels.
  const Lattice lattice{size};
  auto minority = [&](std::size_t i) { return (on[i] != 0) == minority_on; };
  const double d_dense =
      d == 2 ? std::sqrt(2.0 / (std::sqrt(3.0) * rho)) : std::cbrt(std::sqrt(2.0) / rho);
  const double seam_radius = 1.5 * d_dense;
  const auto near = offsets_within(size, std::max({seam_radius, 3.0 * d_dense, 2.0}));
  // Pixels at least `reach` from every edge see their neighbours at fixed index offsets: no
  // modulo in the inner loop, which dominates the cost on large masks.
  long reach = 0;
  std::vector<long> linear(near.size());
  for (std::size_t j = 0; j < near.size(); ++j) {
    const Offset& off = near[j].second;
    reach = std::max({reach, std::abs(off[0]), std::abs(off[1]), std::abs(off[2])});
    linear[j] =
        off[0] + static_cast<long>(size[0]) * (off[1] + static_cast<long>(size[1]) * off[2]);
  }
  auto away_from_edges = [&](std::size_t c, std::size_t n) {
    return static_cast<long>(c) >= reach && static_cast<long>(c) + reach < static_cast<long>(n);
  };
  std::size_t adjacent = 0, touching = 0;
  std::vector<float>& nearest = work.nearest;
  nearest.clear();
  nearest.reserve(n_minority);
  std::array<std::vector<double>, 3> crossings;
  for (int a = 0; a < d; ++a) crossings[a].assign(size[a], 0.0);
  for (std::size_t z = 0; z < size[2]; ++z)
    for (std::size_t y = 0; y < size[1]; ++y)
      for (std::size_t x = 0; x < size[0]; ++x) {
        const std::size_t i = (z * size[1] + y) * size[0] + x;
        if (!minority(i)) continue;
        double nn = kNaN;
        const std::array<std::size_t, 3> c{x, y, z};
        const bool inside = away_from_edges(x, size[0]) && away_from_edges(y, size[1]) &&
                            (d == 2 || away_from_edges(z, size[2]));
        for (std::size_t j = 0; j < near.size(); ++j) {
          const auto& [len, off] = near[j];
          if (len > seam_radius && !std::isnan(nn)) break;
          const std::size_t q = inside ? static_cast<std::size_t>(static_cast<long>(i) + linear[j])
                                       : lattice.wrap(x, y, z, off);
          if (!minority(q)) continue;
          if (std::isnan(nn)) nn = len;
          // Each close pair once (the lexicographically positive offset): count the grid
          // lines between pixel columns (rows, layers) that its segment crosses; line j lies
          // between coordinates j and j + 1, line n - 1 is the wrap seam.
          const bool positive =
              off[2] > 0 || (off[2] == 0 && (off[1] > 0 || (off[1] == 0 && off[0] > 0)));
          if (len <= seam_radius && positive) {
            for (int a = 0; a < d; ++a) {
              const long step = off[a] > 0 ? 1 : -1;
              const long ln = static_cast<long>(size[a]);
              for (long t = 0; t != off[a]; t += step) {
                long line = static_cast<long>(c[a]) + (step > 0 ? t : t - 1);
                // |off| < n / 2, so one wrap at most: no division in this inner loop.
                if (line < 0) line += ln;
                if (line >= ln) line -= ln;
                crossings[a][line] += 1.0;
              }
            }
          }
        }
        if (std::isnan(nn)) {
          // Farther than the offset table: widen the search until something is found.
          for (double r = 2 * near.back().first + 2;; r *= 2) {
            const auto far = offsets_within(size, r);
            for (const auto& [len, off] : far)
              if (minority(lattice.wrap(x, y, z, off))) {
                nn = len;
                break;
              }
            if (!std::isnan(nn) || r > static_cast<double>(size[0] + size[1] + size[2])) break;
          }
        }
        if (!std::isnan(nn)) {
          nearest.push_back(static_cast<float>(nn));
          if (nn * nn <= 2.0 + 1e-9) ++adjacent;
          // The 3^d - 1 neighbours are exactly the offsets with |d|^2 <= d.
          if (nn * nn <= d + 1e-9) ++touching;
        }
      }
  out.adjacent_fraction = static_cast<double>(adjacent) / nm;
  out.touching = static_cast<double>(touching) / nm;
  if (!nearest.empty()) {
    const std::size_t k = static_cast<std::size_t>(0.01 * static_cast<double>(nearest.size() - 1));
    std::nth_element(nearest.begin(), nearest.begin() + static_cast<long>(k), nearest.end());
    out.rho_p01 = nearest[k] / d_dense;
  } else {
    out.rho_p01 = kNaN;
  }
  double seam_count = 0, interior = 0;
  for (int a = 0; a < d; ++a) {
    if (size[a] < 3) continue;
    double inside = 0;
    for (std::size_t j = 0; j + 1 < size[a]; ++j) inside += crossings[a][j];
    seam_count += crossings[a][size[a] - 1];
    interior += inside / static_cast<double>(size[a] - 1);
  }
  out.seam = interior > 0 ? seam_count / interior : kNaN;
  return out;
}

}  // namespace

double mask_value(const Mask& mask, std::size_t i) {
  if (mask.levels == 0) return mask.values[i];
  return (mask.values[i] + 0.5) / static_cast<double>(mask.levels);
}

std::vector<std::uint8_t> threshold(const Mask& mask, double level) {
  std::vector<std::uint8_t> on(mask.values.size());
  for (std::size_t i = 0; i < on.size(); ++i) on[i] = mask_value(mask, i) < level ? 1 : 0;
  return on;
}

MaskLevel pattern_metrics(const Size& size, const std::vector<std::uint8_t>& on, double sigma,
                          bool keep_images) {
  Workspace work;
  return pattern_metrics_with(size, on, gaussian_spectrum(size, sigma), keep_images, work);
}

double grey_low_band(const Mask& mask) {
  const Size& size = mask.size;
  const std::size_t total = size[0] * size[1] * size[2];
  double mean = 0;
  for (std::size_t i = 0; i < total; ++i) mean += mask_value(mask, i);
  mean /= static_cast<double>(total);
  std::vector<Complex> spectrum(total);
  double variance = 0;
  for (std::size_t i = 0; i < total; ++i) {
    const double v = mask_value(mask, i) - mean;
    spectrum[i] = v;
    variance += v * v;
  }
  variance /= static_cast<double>(total);
  if (!(variance > 0)) return kNaN;
  fft_nd(spectrum, size, false);
  // |k|^2 < 1/64 per axis in cycles per pixel, tested as 64 |k|^2 < 1.
  double sum = 0, count = 0;
  for (std::size_t z = 0; z < size[2]; ++z)
    for (std::size_t y = 0; y < size[1]; ++y)
      for (std::size_t x = 0; x < size[0]; ++x) {
        const std::size_t i = (z * size[1] + y) * size[0] + x;
        if (i == 0) continue;
        double ff = 0;
        const std::size_t k[3] = {x, y, z};
        for (int a = 0; a < 3; ++a) {
          const double f =
              static_cast<double>(signed_index(k[a], size[a])) / static_cast<double>(size[a]);
          ff += f * f;
        }
        if (64 * ff >= 1) continue;
        sum += std::norm(spectrum[i]);
        count += 1;
      }
  return count > 0 ? sum / count / (static_cast<double>(total) * variance) : kNaN;
}

double checkerboard_fraction(const Size& size, const std::vector<std::uint8_t>& on) {
  std::size_t count = 0;
  for (std::size_t z = 0; z < size[2]; ++z)
    for (std::size_t y = 0; y < size[1]; ++y) {
      const std::uint8_t* row = on.data() + (z * size[1] + y) * size[0];
      const std::uint8_t* next = on.data() + (z * size[1] + (y + 1) % size[1]) * size[0];
      for (std::size_t x = 0; x < size[0]; ++x) {
        const std::size_t x1 = (x + 1) % size[0];
        const bool a = row[x], b = row[x1], c = next[x], d = next[x1];
        count += a == d && b == c && a != b;
      }
    }
  return static_cast<double>(count) / static_cast<double>(on.size());
}

MaskMetrics analyze_mask(const Mask& mask, const MaskOptions& options) {
  const std::size_t total = mask.size[0] * mask.size[1] * mask.size[2];
  if (total == 0 || mask.values.size() != total)
    throw Error(ErrorCode::invalid_argument, "mask", "the mask is empty or its size is wrong");
  for (const double level : options.levels)
    if (!(level > 0 && level < 1))
      throw Error(ErrorCode::invalid_argument, "levels", "threshold levels must lie in (0, 1)");
  if (!(options.sigma > 0)) throw Error(ErrorCode::invalid_argument, "sigma", "sigma must be > 0");
  MaskMetrics out;
  out.size = mask.size;

  std::vector<double> sorted(total);
  for (std::size_t i = 0; i < total; ++i) sorted[i] = mask_value(mask, i);
  std::sort(sorted.begin(), sorted.end());
  out.permutation = std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
  // Flatness: KS distance to the uniform law. An integer mask is compared at its level
  // boundaries (fraction of values <= v against (v + 1) / levels), where a perfectly flat
  // histogram gives 0; a float mask sample by sample.
  const double n = static_cast<double>(total);
  double ks = 0;
  for (std::size_t i = 0; i < total; ++i) {
    if (mask.levels > 0) {
      if (i + 1 < total && sorted[i + 1] == sorted[i]) continue;
      const double upper = sorted[i] + 0.5 / static_cast<double>(mask.levels);
      ks = std::max(ks, std::abs(static_cast<double>(i + 1) / n - upper));
    } else {
      ks = std::max({ks, std::abs(static_cast<double>(i + 1) / n - sorted[i]),
                     std::abs(static_cast<double>(i) / n - sorted[i])});
    }
  }
  out.flat = ks;
  out.grey_low_band = grey_low_band(mask);
  out.checkerboard = checkerboard_fraction(mask.size, threshold(mask, 0.5));

  const std::vector<double> g_hat = gaussian_spectrum(mask.size, options.sigma);
  Workspace work;
  for (const double level : options.levels) {
    MaskLevel m =
        pattern_metrics_with(mask.size, threshold(mask, level), g_hat, options.keep_images, work);
    m.level = level;
    out.levels.push_back(std::move(m));
  }
  return out;
}

}  // namespace pdsgen::analyze
