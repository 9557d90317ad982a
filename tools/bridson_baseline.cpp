// Bridson's sampler on a periodic box, the baseline of pdsgen_bench (see bridson_baseline.h).
//
// This work is based on: Bridson, "Fast Poisson disk sampling in arbitrary dimensions"
// (SIGGRAPH 2007 sketches).
#include "bridson_baseline.h"

#include <pdsgen/constants.h>
#include <pdsgen/rng.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>
#include <string>

namespace pdsgen::bench {

namespace {

constexpr std::uint32_t kNoPoint = 0xffffffffu;
// The widest neighbour window per axis (2 * reach + 1). With cells of side close to R / sqrt(d)
// the reach is 2; only boxes a few R wide, whose cell count rounds up a lot, need 3.
constexpr int kMaxWindow = 7;
// Saturation coverages (pdsgen/constants.h), used only to reserve the output once: Bridson stops
// well below saturation (about 0.88 of it in 2D, 0.79 in 3D), so in practice the reservation is
// not outgrown and the peak holds no reallocation copy, as a tuned implementation would arrange.
constexpr double kSaturation2d = kSaturationCoverage2d;
constexpr double kSaturation3d = kSaturationCoverage3d;

// Maps x from [-extent, 2 * extent) into [0, extent). x - extent is exact there (Sterbenz);
// x + extent can round up to extent for a tiny negative x, which is the same point as 0.
inline double wrap(double x, double extent) {
  if (x < 0.0) {
    x += extent;
    return x < extent ? x : 0.0;
  }
  return x < extent ? x : x - extent;
}

template <int D>
std::vector<double> sample_dim(const BridsonParams& params, BridsonStats* stats) {
  const double r = params.radius;
  const double r2 = r * r;
  if (!(r > 0.0) || !std::isfinite(r)) throw std::invalid_argument("bridson: radius must be > 0");
  if (params.candidates < 1) throw std::invalid_argument("bridson: candidates must be >= 1");

  std::array<double, D> extent{}, inv_side{}, side{};
  std::array<int, D> n{}, reach{};
  std::array<std::uint32_t, D> stride{};
  std::uint64_t cells = 1;
  for (int a = 0; a < D; ++a) {
    extent[a] = params.extent[a];
    if (!(extent[a] > 0.0) || !std::isfinite(extent[a]))
      throw std::invalid_argument("bridson: extent must be > 0");
    const double want = std::ceil(extent[a] * std::sqrt(static_cast<double>(D)) / r);
    if (want > double{1 << 24}) throw std::invalid_argument("bridson: box too large");
    n[a] = static_cast<int>(want);
    side[a] = extent[a] / n[a];
    inv_side[a] = n[a] / extent[a];
    reach[a] = static_cast<int>(std::ceil(r / side[a]));
    // A window that wraps onto itself would test one cell twice with different images.
    if (2 * reach[a] + 1 > std::min(n[a], kMaxWindow))
      throw std::invalid_argument("bridson: box too small for the neighbour window");
    stride[a] = static_cast<std::uint32_t>(cells);
    cells *= static_cast<std::uint64_t>(n[a]);
    if (cells >= kNoPoint) throw std::invalid_argument("bridson: too many grid cells");
  }

  // The other cells that can hold a point nearer than R to some point of the centre cell, sorted
  // by their gap to it so that the likely rejecters are tested first and the loop exits early.
  struct Offset {
    std::array<std::uint8_t, D> slot;  // index into the per-axis window, 0 .. 2 * reach
    std::int64_t delta;                // linear index step, valid where the window does not wrap
    double gap2;
  };
  std::vector<Offset> offsets;
  {
    std::array<int, D> o{};
    for (int a = 0; a < D; ++a) o[a] = -reach[a];
    for (;;) {
      double gap2 = 0.0;
      Offset off{};
      for (int a = 0; a < D; ++a) {
        const double g = std::max(std::abs(o[a]) - 1, 0) * side[a];
        gap2 += g * g;
        off.slot[a] = static_cast<std::uint8_t>(o[a] + reach[a]);
        off.delta += std::int64_t{o[a]} * stride[a];
      }
      bool centre = true;
      for (int a = 0; a < D; ++a) centre = centre && o[a] == 0;
      if (gap2 < r2 && !centre) {  // the centre cell is tested first, on its own
        off.gap2 = gap2;
        offsets.push_back(off);
      }
      int a = 0;  // odometer step over the window
      for (; a < D && ++o[a] > reach[a]; ++a) o[a] = -reach[a];
      if (a == D) break;
    }
    std::stable_sort(offsets.begin(), offsets.end(),
                     [](const Offset& x, const Offset& y) { return x.gap2 < y.gap2; });
  }

  double volume = 1.0;
  for (int a = 0; a < D; ++a) volume *= extent[a];
  const double small_ball = D == 2 ? kPi * r2 / 4.0 : kPi * r2 * r / 6.0;
  const double saturation = D == 2 ? kSaturation2d : kSaturation3d;
  std::vector<double> pos;
  pos.reserve(static_cast<std::size_t>(saturation * volume / small_ball + 64.0) * D);
  std::vector<std::uint32_t> grid(cells, kNoPoint);
  std::vector<std::uint32_t> active;

  auto cell_of = [&](const double* x) {
    std::array<int, D> c{};
    for (int a = 0; a < D; ++a) {
      c[a] = static_cast<int>(x[a] * inv_side[a]);
      if (c[a] >= n[a]) c[a] = n[a] - 1;  // x * inv_side can round up to n for x just below L
    }
    return c;
  };
  auto add = [&](const double* x, std::uint32_t cell) {
    const auto id = static_cast<std::uint32_t>(pos.size() / D);
    pos.insert(pos.end(), x, x + D);
    grid[cell] = id;
    active.push_back(id);
  };
  auto linear = [&](const std::array<int, D>& c) {
    std::uint32_t cell = 0;
    for (int a = 0; a < D; ++a) cell += static_cast<std::uint32_t>(c[a]) * stride[a];
    return cell;
  };

  // True if x (in cell c) is at least R from every point, i.e. it may be added.
  auto fits = [&](const double* x, const std::array<int, D>& c) {
    // A cell holds at most one point, and any point sharing the candidate's cell is within
    // side * sqrt(d) <= R of it, so an occupied own cell rejects without a distance test.
    const std::uint32_t centre = linear(c);
    if (grid[centre] != kNoPoint) return false;
    // Fast path for the cells whose window does not wrap (all but a thin shell of the grid):
    // fixed linear steps and no image shifts.
    bool interior = true;
    for (int a = 0; a < D; ++a) interior = interior && c[a] >= reach[a] && c[a] < n[a] - reach[a];
    if (interior) {
      for (const Offset& off : offsets) {
        const std::uint32_t id = grid[static_cast<std::size_t>(centre + off.delta)];
        if (id == kNoPoint) continue;
        const double* q = &pos[std::size_t{id} * D];
        double d2 = 0.0;
        for (int a = 0; a < D; ++a) {
          const double d = x[a] - q[a];
          d2 += d * d;
        }
        if (d2 < r2) return false;
      }
      return true;
    }
    // Per axis: the linear index part and the minimum-image shift of each window column.
    std::array<std::array<std::uint32_t, kMaxWindow>, D> wcell;
    std::array<std::array<double, kMaxWindow>, D> wshift;
    for (int a = 0; a < D; ++a) {
      for (int j = 0; j <= 2 * reach[a]; ++j) {
        int k = c[a] + j - reach[a];
        double shift = 0.0;
        if (k < 0) {
          k += n[a];
          shift = extent[a];  // the neighbour lies near L; its nearest image is at q - L
        } else if (k >= n[a]) {
          k -= n[a];
          shift = -extent[a];
        }
        wcell[a][j] = static_cast<std::uint32_t>(k) * stride[a];
        wshift[a][j] = shift;
      }
    }
    for (const Offset& off : offsets) {
      std::uint32_t cell = 0;
      for (int a = 0; a < D; ++a) cell += wcell[a][off.slot[a]];
      const std::uint32_t id = grid[cell];
      if (id == kNoPoint) continue;
      const double* q = &pos[std::size_t{id} * D];
      double d2 = 0.0;
      for (int a = 0; a < D; ++a) {
        const double d = x[a] - q[a] + wshift[a][off.slot[a]];
        d2 += d * d;
      }
      if (d2 < r2) return false;
    }
    return true;
  };

  Xoshiro256pp rng(params.seed);
  std::uint64_t tested = 0;
  {
    double x[D];
    for (int a = 0; a < D; ++a) x[a] = wrap(rng.uniform() * extent[a], extent[a]);
    add(x, linear(cell_of(x)));
  }
  while (!active.empty()) {
    const std::size_t slot = static_cast<std::size_t>(rng.below(active.size()));
    double base[D];
    std::copy_n(&pos[std::size_t{active[slot]} * D], D, base);  // pos may grow below
    bool found = false;
    for (int t = 0; t < params.candidates && !found; ++t) {
      double off[D];
      double d2;
      do {
        d2 = 0.0;
        for (int a = 0; a < D; ++a) {
          off[a] = (4.0 * rng.uniform() - 2.0) * r;
          d2 += off[a] * off[a];
        }
      } while (d2 < r2 || d2 >= 4.0 * r2);
      double x[D];
      for (int a = 0; a < D; ++a) x[a] = wrap(base[a] + off[a], extent[a]);
      const std::array<int, D> c = cell_of(x);
      ++tested;
      if (fits(x, c)) {
        add(x, linear(c));
        found = true;
      }
    }
    if (!found) {
      active[slot] = active.back();
      active.pop_back();
    }
  }

  if (stats) {
    stats->cells = cells;
    stats->candidates_tested = tested;
  }
  return pos;
}

}  // namespace

std::vector<double> bridson_sample(const BridsonParams& params, BridsonStats* stats) {
  if (params.dimension == 2) return sample_dim<2>(params, stats);
  if (params.dimension == 3) return sample_dim<3>(params, stats);
  throw std::invalid_argument("bridson: dimension must be 2 or 3");
}

}  // namespace pdsgen::bench
