// Full-rank threshold (dither) masks on a periodic pixel lattice, 2D and 3D.
//
// The ranks come in three stages, sparsest first, and two final passes:
// 1. Lattice Poisson-disk passes: random sequential adsorption on the pixel centres (visit the
//    pixels in a random order, keep one unless a kept pixel lies within < r) run to saturation,
//    first at the top radius R (--radius, or kDefaultMaskRadius) with nothing kept, then at
//    radii shrinking by sqrt(2) down to kDefaultMaskRadius, each constrained by the pixels kept
//    before. The R pass alone decides the R level, so that level is exactly a maximal
//    Poisson-disk set of radius R on the lattice. Ranks follow the order of acceptance.
// 2. Sparse levels: nested subsets of the R set, each a maximal set of radius sqrt(2) times the
//    previous one among the points of the previous subset (McCool & Fiume's hierarchy, built
//    downwards so that the R level stays untouched); the sparsest subset gets the lowest ranks,
//    and each shell (a set minus its subset) is ranked by void-and-cluster among its own pixels,
//    so that the levels inside a shell are blue as well.
// 3. Void-and-cluster (Ulichney 1993) from the densest lattice set up to every pixel: the
//    empty pixel with the least Gaussian energy (the largest void) gets the next rank. The
//    energy is linear in the pattern, so beyond half density this is also Ulichney's "tightest
//    cluster of the minority (empty) pixels" and the complement stays blue without a separate
//    phase. The kernel is cut off at `cutoff` pixels: stage 1 leaves no pixel farther than
//    kDefaultMaskRadius < cutoff from a set pixel, so no energy is zero and no void goes unseen.
//    Energies are updated incrementally (k kernel pixels per step) and the minimum is kept by
//    per-block minima under a tournament tree, so a step costs O(k + block + log N) instead of
//    the O(N) scan and O(N) energy update of the textbook method.
// 4. A swap pass (swap_pass()): nearby pixels whose ranks lie between the sparsest and the
//    densest levels swap ranks where that lowers the low-frequency power of the rank field
//    (the mask as one random number a pixel) together with the levels' Gaussian energies.
//    Void-and-cluster picks each pixel for one level at a time, and the narrow kernel near half
//    density leaves slow variations of the grey value that no single level shows.
// 5. In 2D, a serial repair (separate_dense_minority()) of the few touching minority pixels
//    that the dense side's levels at 0.9 and above would otherwise keep.
// With threads, each stage's starting energies (and each shell's) are summed by slabs of rows,
// and in 2D the void-and-cluster picks too (fill_slabs(): picks whose kernels cannot overlap
// commute), and the swap pass's bands; the lattice passes, the subsets and the shells' picks
// run on the calling thread.
// The mask is the one-thread mask, bit for bit.
// No libm function decides a rank, so every CPU gives the same mask: the kernel's exponential is
// plain_exp(), and sqrt, floor and ceil are exactly rounded IEEE operations.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <limits>
#include <queue>
#include <string>
#include <vector>

#include "parallel.h"
#include "pdsgen/error.h"
#include "pdsgen/mask.h"
#include "pdsgen/mask_kernel.h"
#include "pdsgen/rng.h"
#include "plain_exp.h"

namespace pdsgen {
namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

// The Gaussian width of fill_shell()'s kernel in units of the radius of the set being
// completed. Measured at 128^2 and 256^2 (grey-value low band, pdsanalyze): 0.3 changes
// nothing, 0.5-0.8 are best and alike, 1.0 is a little worse.
constexpr double kShellSigma = 0.6;
// ... and at most this many pixels, so that a kernel holds at most about 4000 pixels (the time
// and memory of a shell stay proportional to its size). Only shells of radius above 20, below
// level 0.002, get a kernel narrower than 0.6 r.
constexpr double kMaxShellSigma = 12;

// The threads' void-and-cluster (fill_slabs()): rounds of about kRoundPicks picks per slab, each
// slab holding at most kSlabRoundCap picks and deferrals in a round (what is left below the
// round's bound falls to the calling thread), so that its buffers have a fixed size.
constexpr double kRoundPicks = 4096;
constexpr std::size_t kSlabRoundCap = 4 * 4096;

struct Lattice {
  int dim = 2;
  int w = 1, h = 1, d = 1;
  std::size_t n = 1;

  int wrap(int v, int size) const { return ((v % size) + size) % size; }
};

// The largest integer k >= 0 with k^2 < r2, or -1 when r2 <= 0.
int reach(double r2) {
  if (r2 <= 0) return -1;
  int k = static_cast<int>(std::sqrt(r2));
  while (k > 0 && static_cast<double>(k) * k >= r2) --k;
  while (static_cast<double>(k + 1) * (k + 1) < r2) ++k;
  return k;
}

// Marks every pixel whose torus distance to pixel p is < sqrt(r2), row span by row span. A span
// wider than the row marks the row; rows reached twice through the wrap are marked twice, which
// is harmless.
void mark_disk(const Lattice& lat, std::uint32_t p, double r2, std::vector<std::uint8_t>& marks) {
  const int x = static_cast<int>(p % lat.w);
  const int y = static_cast<int>((p / lat.w) % lat.h);
  const int z = static_cast<int>(p / (static_cast<std::size_t>(lat.w) * lat.h));
  const int rz = lat.dim == 3 ? reach(r2) : 0;
  for (int dz = -rz; dz <= rz; ++dz) {
    const double rem_z = r2 - static_cast<double>(dz) * dz;
    const int ry = reach(rem_z);
    const int zz = lat.wrap(z + dz, lat.d);
    for (int dy = -ry; dy <= ry; ++dy) {
      const int rx = reach(rem_z - static_cast<double>(dy) * dy);
      const int yy = lat.wrap(y + dy, lat.h);
      std::uint8_t* row = marks.data() + (static_cast<std::size_t>(zz) * lat.h + yy) * lat.w;
      if (2 * rx + 1 >= lat.w) {
        std::memset(row, 1, lat.w);
        continue;
      }
      const int x0 = x - rx, x1 = x + rx;  // inclusive
      if (x0 < 0) {
        std::memset(row, 1, x1 + 1);
        std::memset(row + x0 + lat.w, 1, -x0);
      } else if (x1 >= lat.w) {
        std::memset(row + x0, 1, lat.w - x0);
        std::memset(row, 1, x1 - lat.w + 1);
      } else {
        std::memset(row + x0, 1, rx * 2 + 1);
      }
    }
  }
}

// Whether a splat centred in image row (y, z) reaches a block row in [begin, end): a kernel
// reaches `reach_y` rows and `reach_z` slices either way, wrapping round the torus.
template <typename BlockRowOf>
bool reaches(int y, int z, int reach_y, int reach_z, std::size_t begin, std::size_t end,
             const BlockRowOf& block_row_of, const Lattice& lat) {
  for (int dz = -reach_z; dz <= reach_z; ++dz) {
    for (int dy = -reach_y; dy <= reach_y; ++dy) {
      const std::size_t r = block_row_of(lat.wrap(y + dy, lat.h), lat.wrap(z + dz, lat.d));
      if (r >= begin && r < end) return true;
    }
  }
  return false;
}

// The slabs of rows that fill() shares among `threads` threads for a kernel of `reach` pixels
// (1: the one-thread loop): 2D only, each at least 8 boxes (2 * reach) high and at least one row
// of 8-pixel blocks.
std::size_t slab_count(const Lattice& lat, int threads, int reach) {
  if (lat.dim != 2) return 1;
  const std::size_t slabs = std::min<std::size_t>(
      static_cast<std::size_t>(threads), static_cast<std::size_t>(lat.h / std::max(1, 16 * reach)));
  return slabs > 1 ? std::min<std::size_t>(slabs, (lat.h + 7) / 8) : 1;
}

// How far v lies outside [lo, hi] on a circle of `size` positions (0 inside).
int circular_gap(int v, int lo, int hi, int size) {
  if (v >= lo && v <= hi) return 0;
  const int before = ((lo - v) % size + size) % size, after = ((v - hi) % size + size) % size;
  return std::min(before, after);
}

template <typename T>
void release(std::vector<T>& items) {
  std::vector<T>().swap(items);
}

template <typename T>
void shuffle(std::vector<T>& items, Xoshiro256pp& rng) {
  for (std::size_t i = items.size(); i > 1; --i) std::swap(items[i - 1], items[rng.below(i)]);
}

// The kernel of fill_shell() for a shell completing a set of radius r: a Gaussian of width
// sigma cut off at 3 sigma, and at half the tile, which a kernel would otherwise wrap around.
struct ShellKernel {
  double sigma;
  int rx, ry, rz;  // reach on each axis
};
ShellKernel shell_kernel_shape(const Lattice& lat, double r) {
  const double sigma = std::min(kShellSigma * r, kMaxShellSigma);
  const int reach = static_cast<int>(std::floor(3 * sigma));
  return {sigma, std::min(reach, (lat.w - 1) / 2), std::min(reach, (lat.h - 1) / 2),
          lat.dim == 3 ? std::min(reach, (lat.d - 1) / 2) : 0};
}
template <typename Fn>
void for_each_shell_offset(const ShellKernel& k, Fn&& fn) {
  const double cutoff2 = 9 * k.sigma * k.sigma;
  for (int dz = -k.rz; dz <= k.rz; ++dz)
    for (int dy = -k.ry; dy <= k.ry; ++dy)
      for (int dx = -k.rx; dx <= k.rx; ++dx) {
        if (static_cast<double>(dx) * dx + dy * dy + dz * dz <= cutoff2) fn(dx, dy, dz);
      }
}
std::size_t shell_kernel_size(const ShellKernel& k) {
  std::size_t n = 0;
  for_each_shell_offset(k, [&](int, int, int) { ++n; });
  return n;
}

class Builder {
 public:
  Builder(const ThresholdParams& params, const detail::MaskKernel& kernel,
          const ProgressCallback& progress)
      : params_(params), kernel_(kernel), progress_(progress), rng_(derive_seed(params.seed, 0)) {
    lat_.dim = params.dimension;
    lat_.w = params.size[0];
    lat_.h = params.size[1];
    lat_.d = params.dimension == 3 ? params.size[2] : 1;
    lat_.n = static_cast<std::size_t>(lat_.w) * lat_.h * lat_.d;
    mask_.grid.dimension = params.dimension;
    mask_.grid.size = {lat_.w, lat_.h, lat_.d};
    mask_.rank.assign(lat_.n, kNone);
  }

  ThresholdMask build() {
    const double top = params_.radius > 0 ? params_.radius : kDefaultMaskRadius;
    // Stage 1: the R pass, then denser constrained passes. The passes' points are ranked after
    // stage 2, so collect them per pass first.
    std::vector<std::vector<std::uint32_t>> passes;
    std::vector<std::uint8_t> marks(lat_.n);
    std::vector<double> radii{top};
    if (top > kDefaultMaskRadius) {
      for (double r = top / std::sqrt(2.0); r > kDefaultMaskRadius * (1 + 1e-9);
           r /= std::sqrt(2.0)) {
        radii.push_back(r);
      }
      radii.push_back(kDefaultMaskRadius);
    }
    std::size_t kept = 0;
    for (double r : radii) {
      passes.push_back(lattice_pass(r, passes, marks));
      kept += passes.back().size();
    }
    mask_.radius = top;
    mask_.radius_level = passes.front().size();

    // Stage 2: nested sparser subsets of the R set; rank the sparsest first.
    std::vector<std::vector<std::uint32_t>> shells;  // R set minus subset, per level, dense first
    std::vector<double> shell_radii;                 // the radius of the set each shell completes
    std::vector<std::uint32_t> current = passes.front();
    for (double r = top * std::sqrt(2.0); current.size() > 1; r *= std::sqrt(2.0)) {
      shell_radii.push_back(r / std::sqrt(2.0));
      std::vector<std::uint32_t> subset, rest;
      std::vector<std::uint32_t> order = current;
      shuffle(order, rng_);
      std::fill(marks.begin(), marks.end(), 0);
      for (std::uint32_t p : order) {
        tick();
        if (marks[p]) {
          rest.push_back(p);
        } else {
          subset.push_back(p);
          mark_disk(lat_, p, r * r, marks);
        }
      }
      rest.shrink_to_fit();
      shells.push_back(std::move(rest));
      current = std::move(subset);
    }
    std::uint32_t next = 0;
    std::vector<std::uint32_t> ranked;
    ranked.reserve(kept);
    for (std::uint32_t p : current) {
      mask_.rank[p] = next++;
      ranked.push_back(p);
    }
    for (std::size_t level = shells.size(); level-- > 0;) {
      for (std::uint32_t p : fill_shell(shells[level], ranked, shell_radii[level])) {
        mask_.rank[p] = next++;
        ranked.push_back(p);
      }
    }
    // The denser lattice passes (--radius above the default) likewise: each adds pixels to the
    // ranked set, in void-and-cluster order.
    for (std::size_t pass = 1; pass < passes.size(); ++pass) {
      for (std::uint32_t p : fill_shell(passes[pass], ranked, radii[pass])) {
        mask_.rank[p] = next++;
        ranked.push_back(p);
      }
    }
    // Void-and-cluster needs none of these: free them (`= {}` would keep the capacity).
    release(marks);
    release(passes);
    release(shells);
    release(ranked);
    void_and_cluster(next);
    release(energy_);
    for (int pass = 0; pass < kernel_.swap_passes; ++pass) swap_pass();
    separate_dense_minority();
    return std::move(mask_);
  }

 private:
  // The final repair (2D): no two pixels of the minority at f = 0.9 touch (8 neighbours), so
  // that no level from 0.9 up has touching minority pixels (their minorities are subsets of
  // it). Void-and-cluster's kernel keeps them apart nearly always, but nothing forbids a
  // pair. In rank order, the lower pixel of each pair swaps ranks with the pixel of the
  // nearest rank below the boundary that touches no minority pixel: only ranks near and above the
  // boundary move, by few pixels, and the permutation stays. Serial, after the threaded stages, so
  // every thread count gives the same mask. In 3D, 26-neighbour touching at 0.9 is common by design
  // (the minority spacing is f^(-1/3)): no repair there.
  void separate_dense_minority() {
    if (lat_.dim != 2 || lat_.w < 3 || lat_.h < 3) return;
    const auto n = static_cast<std::uint32_t>(lat_.n);
    // The minority's first rank, the lowest of the 8- and 16-bit masks' (rank_level() of at
    // least the first level v with (v + 1/2) / levels >= 0.9) and the float mask's.
    auto first = static_cast<std::uint32_t>(std::ceil(0.9 * n - 0.5));
    for (const std::uint64_t levels : {256u, 65536u}) {
      const auto v = static_cast<std::uint64_t>(std::ceil(0.9 * static_cast<double>(levels) - 0.5));
      first = std::min(first, static_cast<std::uint32_t>((v * n + levels - 1) / levels));
    }
    if (first == 0 || first >= n) return;
    // The pixel of each rank from `low`: the minority and as many ranks below it.
    const std::uint32_t low = first - std::min(first, n - first);
    std::vector<std::uint32_t> at(n - low);
    for (std::uint32_t p = 0; p < n; ++p) {
      if (mask_.rank[p] >= low) at[mask_.rank[p] - low] = p;
    }
    // Whether a pixel other than `except` among p's 8 neighbours is in the minority.
    const auto touches = [&](std::uint32_t p, std::uint32_t except) {
      const int x = static_cast<int>(p % lat_.w), y = static_cast<int>(p / lat_.w);
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const auto q = static_cast<std::uint32_t>(lat_.wrap(y + dy, lat_.h) * lat_.w +
                                                    lat_.wrap(x + dx, lat_.w));
          if (q != p && q != except && mask_.rank[q] >= first) return true;
        }
      return false;
    };
    for (std::uint32_t r = first; r < n; ++r) {
      const std::uint32_t p = at[r - low];
      if (!touches(p, kNone)) continue;
      for (std::uint32_t c = first; c-- > low;) {
        const std::uint32_t q = at[c - low];
        if (touches(q, p)) continue;
        std::swap(mask_.rank[p], mask_.rank[q]);
        std::swap(at[r - low], at[c - low]);
        break;
      }
    }
  }

  // The final swap pass: neighbouring pixels swap ranks where that lowers, over N,
  //   E = sum over pixel pairs i != j of G(i - j) (v_i - 1/2) (v_j - 1/2)
  //       + swap_levels * (the sum over levels of the set pixels' Gaussian energies),
  // v the rank over N. The first term is the rank field's power weighted by the Gaussian's
  // spectrum, which is large only at low frequencies (the grey-value band); the second keeps
  // each level blue. With S_i the sum over j != i of G(i - j) (v_j - 1/2), swapping p and q
  // (d = v_q - v_p) changes the first term by 2 d (S_p - S_q - G(p - q) d). Only ranks in
  // [swap_low, swap_high) above the sparse side's Poisson-disk levels move, and by at most
  // swap_gap, so the sparsest and densest levels stay as they are.
  void swap_pass() {
    const double n = static_cast<double>(lat_.n);
    const auto low = static_cast<std::uint32_t>(
        std::max<double>(static_cast<double>(mask_.radius_level), std::ceil(kernel_.swap_low * n)));
    const auto high = static_cast<std::uint32_t>(std::floor(kernel_.swap_high * n));
    const auto gap = static_cast<std::uint32_t>(kernel_.swap_gap * n);
    // Gaussians cut off at 3 sigma and at half the tile (a kernel must not wrap onto itself);
    // the field's on a square (it is separable: its starting sums cost 2 or 3 passes of one
    // axis each), the levels' on a disk.
    const auto gaussian = [&](double sigma, bool square) {
      const int r =
          std::min({static_cast<int>(std::floor(3 * sigma)), (lat_.w - 1) / 2, (lat_.h - 1) / 2});
      const int rz = lat_.dim == 3 ? std::min(r, (lat_.d - 1) / 2) : 0;
      std::vector<double> axis(static_cast<std::size_t>(std::max(r, 0)) + 1);
      for (std::size_t a = 0; a < axis.size(); ++a) {
        axis[a] = detail::plain_exp(-static_cast<double>(a * a) / (2 * sigma * sigma));
      }
      std::vector<Offset> offsets;
      offsets.reserve(static_cast<std::size_t>(2 * r + 1) * (2 * r + 1) * (2 * rz + 1));
      for (int dz = -rz; dz <= rz; ++dz)
        for (int dy = -r; dy <= r; ++dy)
          for (int dx = -r; dx <= r; ++dx) {
            const double d2 = static_cast<double>(dx) * dx + dy * dy + dz * dz;
            if (d2 == 0 || (!square && d2 > 9 * sigma * sigma)) continue;
            const std::ptrdiff_t linear =
                (static_cast<std::ptrdiff_t>(dz) * lat_.h + dy) * lat_.w + dx;
            const double weight = axis[std::abs(dx)] * axis[std::abs(dy)] * axis[std::abs(dz)];
            offsets.push_back({dx, dy, dz, linear, static_cast<float>(weight)});
          }
      return std::make_pair(std::move(offsets), std::move(axis));
    };
    const auto field_kernel = gaussian(kernel_.swap_sigma, true);
    const std::vector<Offset>& field = field_kernel.first;  // (lambdas cannot capture bindings)
    const std::vector<double>& field_axis = field_kernel.second;
    const std::vector<Offset> level = gaussian(kernel_.swap_level_sigma, false).first;
    std::vector<Offset> candidates;
    candidates.reserve(field.size());
    for (const Offset& o : field) {
      if (std::max({std::abs(o.dx), std::abs(o.dy), std::abs(o.dz)}) <= kernel_.swap_reach) {
        candidates.push_back(o);
      }
    }
    if (field.empty() || candidates.empty() || high <= low) return;
    int reach = 0;
    for (const std::vector<Offset>* offsets : {&field, &level}) {
      for (const Offset& o : *offsets) {
        reach = std::max({reach, std::abs(o.dx), std::abs(o.dy), std::abs(o.dz)});
      }
    }
    const int reach_z = lat_.dim == 3 ? reach : 0;
    const std::vector<int> wrap_x = wrap_table(lat_.w, reach), wrap_y = wrap_table(lat_.h, reach),
                           wrap_z = wrap_table(lat_.d, reach_z);
    // fn(q, offset) for the pixels q = p + offset (offsets within `reach`).
    const auto around = [&](std::size_t p, const std::vector<Offset>& offsets, auto&& fn) {
      const int x = static_cast<int>(p % lat_.w), y = static_cast<int>((p / lat_.w) % lat_.h),
                z = static_cast<int>(p / (static_cast<std::size_t>(lat_.w) * lat_.h));
      if (x >= reach && x + reach < lat_.w && y >= reach && y + reach < lat_.h && z >= reach_z &&
          z + reach_z < lat_.d) {
        for (const Offset& o : offsets) fn(static_cast<std::size_t>(p + o.linear), o);
        return;
      }
      for (const Offset& o : offsets) {
        fn((static_cast<std::size_t>(wrap_z[z + o.dz + reach_z]) * lat_.h +
            wrap_y[y + o.dy + reach]) *
                   lat_.w +
               wrap_x[x + o.dx + reach],
           o);
      }
    };
    const auto value = [&](std::size_t p) {
      return static_cast<float>((mask_.rank[p] + 0.5) / n - 0.5);
    };
    // S: the field's Gaussian over each axis in turn (x, y, z), then without the pixel itself.
    std::vector<float> sum(lat_.n), line;
    for (std::size_t p = 0; p < lat_.n; ++p) sum[p] = value(p);
    const int axis_reach = static_cast<int>(field_axis.size()) - 1;
    const std::size_t strides[3] = {1, static_cast<std::size_t>(lat_.w),
                                    static_cast<std::size_t>(lat_.w) * lat_.h};
    const int sides[3] = {lat_.w, lat_.h, lat_.d};
    for (int a = 0; a < lat_.dim; ++a) {
      const int side = sides[a];
      const int r = std::min(axis_reach, (side - 1) / 2);
      const std::vector<int> wrap = wrap_table(side, r);
      line.resize(static_cast<std::size_t>(side));
      // The lines along axis a: one from each pixel with coordinate 0 on it.
      const std::size_t block = strides[a] * static_cast<std::size_t>(side);
      for (std::size_t outer = 0; outer < lat_.n; outer += block) {
        for (std::size_t start = outer; start < outer + strides[a]; ++start) {
          for (int i = 0; i < side; ++i) line[i] = sum[start + i * strides[a]];
          for (int i = 0; i < side; ++i) {
            float t = 0;
            for (int o = -r; o <= r; ++o) {
              t += static_cast<float>(field_axis[std::abs(o)]) * line[wrap[i + o + r]];
            }
            sum[start + i * strides[a]] = t;
          }
        }
      }
    }
    for (std::size_t p = 0; p < lat_.n; ++p) sum[p] -= value(p);
    // The levels' energy change of moving the set pixel of levels (a, b] from p (rank a) to q
    // (rank b), over N: a neighbour of rank r is set in b - max(a, r) of those levels.
    const auto level_change = [&](std::size_t p, std::size_t q) {
      const std::uint32_t a = mask_.rank[p], b = mask_.rank[q];
      const auto count = [&](std::size_t j) {
        const std::uint32_t r = mask_.rank[j];
        return r >= b ? 0.0f : static_cast<float>(b - std::max(a, r));
      };
      float e = 0;
      around(q, level, [&](std::size_t j, const Offset& o) {
        if (j != p) e += o.weight * count(j);
      });
      around(p, level, [&](std::size_t j, const Offset& o) { e -= o.weight * count(j); });
      return e / static_cast<float>(n);
    };
    const auto level_weight = static_cast<float>(kernel_.swap_levels);
    // Pixel p's swaps, in the candidates' order; near: room for the candidates' pixels.
    const auto visit = [&](std::size_t p, std::vector<std::size_t>& near) {
      if (mask_.rank[p] < low || mask_.rank[p] >= high) return;
      // The candidates' pixels first (a loop the compiler keeps tight), then the few within
      // the rank gap.
      std::size_t count = 0;
      around(p, candidates, [&](std::size_t q, const Offset&) { near[count++] = q; });
      for (std::size_t k = 0; k < count; ++k) {
        const std::size_t q = near[k];
        const std::uint32_t rp = mask_.rank[p], rq = mask_.rank[q];
        if (rq < low || rq >= high || (rp > rq ? rp - rq : rq - rp) > gap) continue;
        const float d = value(q) - value(p);
        // The rank field's term first (O(1)): only a swap that lowers it is worth the levels'.
        float change = d * (sum[p] - sum[q] - candidates[k].weight * d);
        if (!(change < 0)) continue;
        if (level_weight > 0) {
          change += level_weight * (rp < rq ? level_change(p, q) : level_change(q, p));
          if (!(change < 0)) continue;
        }
        std::swap(mask_.rank[p], mask_.rank[q]);
        // p's value grew by d, q's fell by d.
        around(p, field, [&](std::size_t j, const Offset& o) { sum[j] += o.weight * d; });
        around(q, field, [&](std::size_t j, const Offset& o) { sum[j] -= o.weight * d; });
      }
    };
    // Every pixel once, by bands of rows (2D) or slices (3D): the even bands, then the odd ones.
    // A pixel's swaps read and write only within `margin` rows of it, and a band is at least
    // 2 * margin + 1 high, so the bands of one parity never touch each other's pixels or sums:
    // the threads share them out, and every count gives the one-thread mask. Inside a band,
    // tiles of 8 x 8 (4 x 4 x 4) pixels in turn, each in one random order, so that the
    // neighbourhoods stay in cache and no direction is favoured.
    const int tile = lat_.dim == 3 ? 4 : 8, tile_z = lat_.dim == 3 ? 4 : 1;
    std::vector<int> in_tile(static_cast<std::size_t>(tile * tile * tile_z));
    for (std::size_t i = 0; i < in_tile.size(); ++i) in_tile[i] = static_cast<int>(i);
    shuffle(in_tile, rng_);
    const int side = lat_.dim == 3 ? lat_.d : lat_.h;
    int candidate_reach = 0;
    for (const Offset& o : candidates) {
      candidate_reach = std::max({candidate_reach, std::abs(o.dx), std::abs(o.dy), std::abs(o.dz)});
    }
    const int margin = candidate_reach + reach;
    const int band_count = std::max(1, side / (2 * margin + 1) / 2 * 2);
    const auto band_of = [&](int i) {
      return std::make_pair(
          static_cast<int>(static_cast<std::int64_t>(side) * i / band_count),
          static_cast<int>(static_cast<std::int64_t>(side) * (i + 1) / band_count));
    };
    const auto sweep = [&](int band, std::vector<std::size_t>& near) {
      const auto [lo, hi] = band_of(band);
      const int y0 = lat_.dim == 3 ? 0 : lo, y1 = lat_.dim == 3 ? lat_.h : hi;
      const int z0 = lat_.dim == 3 ? lo : 0, z1 = lat_.dim == 3 ? hi : 1;
      for (int tz = z0; tz < z1; tz += tile_z)
        for (int ty = y0; ty < y1; ty += tile)
          for (int tx = 0; tx < lat_.w; tx += tile)
            for (int i : in_tile) {
              const int x = tx + i % tile, y = ty + (i / tile) % tile, z = tz + i / (tile * tile);
              if (x >= lat_.w || y >= y1 || z >= z1) continue;
              visit((static_cast<std::size_t>(z) * lat_.h + y) * lat_.w + x, near);
            }
    };
    const ProgressCallback report = [&](double) { return !progress_ || progress_(fraction_); };
    for (int parity = 0; parity < std::min(band_count, 2); ++parity) {
      const auto bands = static_cast<std::size_t>((band_count - parity + 1) / 2);
      detail::parallel_for(params_.threads, bands, report, kCancelled,
                           [&](std::size_t begin, std::size_t end, const detail::Steps& step) {
                             std::vector<std::size_t> near(candidates.size());
                             for (std::size_t i = begin; i < end && step(); ++i) {
                               sweep(static_cast<int>(2 * i) + parity, near);
                             }
                           });
    }
  }

  // Random sequential adsorption on the lattice at radius r, constrained by the pixels of the
  // earlier passes; returns the pixels it keeps, in order of acceptance.
  std::vector<std::uint32_t> lattice_pass(double r,
                                          const std::vector<std::vector<std::uint32_t>>& earlier,
                                          std::vector<std::uint8_t>& marks) {
    std::fill(marks.begin(), marks.end(), 0);
    const double r2 = r * r;
    for (const std::vector<std::uint32_t>& pass : earlier) {
      for (std::uint32_t p : pass) mark_disk(lat_, p, r2, marks);
    }
    std::vector<std::uint32_t> order(lat_.n);
    for (std::size_t i = 0; i < lat_.n; ++i) order[i] = static_cast<std::uint32_t>(i);
    shuffle(order, rng_);
    std::vector<std::uint32_t> accepted;
    for (std::uint32_t p : order) {
      tick();
      if (marks[p]) continue;
      accepted.push_back(p);
      mark_disk(lat_, p, r2, marks);
    }
    accepted.shrink_to_fit();  // kept to the end: no slack from growing
    return accepted;
  }

  // Wrap table of an axis: coordinate + offset + r -> wrapped coordinate, for |offset| <= r.
  std::vector<int> wrap_table(int size, int r) const {
    std::vector<int> t(static_cast<std::size_t>(size) + 2 * r);
    for (int i = 0; i < size + 2 * r; ++i) t[i] = lat_.wrap(i - r, size);
    return t;
  }

  // The order in which a shell's pixels join the `ranked` ones: void-and-cluster restricted to
  // the shell (the empty shell pixel of least Gaussian energy first), so that the levels
  // between two nested sets are blue too; in acceptance order they would be the coarser set
  // plus a random part of the shell. The kernel's width follows the spacing of the set the
  // shell completes (its radius r). Energies only grow, so a heap with stale entries
  // re-pushed when popped yields the least energy.
  std::vector<std::uint32_t> fill_shell(const std::vector<std::uint32_t>& shell,
                                        const std::vector<std::uint32_t>& ranked, double r) {
    const ShellKernel shape = shell_kernel_shape(lat_, r);
    const int rx = shape.rx, ry = shape.ry, rz = shape.rz;
    const double sigma = shape.sigma;
    struct Near {
      std::ptrdiff_t linear;
      int dx, dy, dz;
      float weight;
    };
    // The Gaussian is separable: one exponential per axis offset, not per kernel pixel.
    std::vector<double> axis(static_cast<std::size_t>(std::max({rx, ry, rz})) + 1);
    for (std::size_t a = 0; a < axis.size(); ++a) {
      axis[a] = detail::plain_exp(-static_cast<double>(a * a) / (2 * sigma * sigma));
    }
    std::vector<Near> kernel;
    kernel.reserve(shell_kernel_size(shape));
    for_each_shell_offset(shape, [&](int dx, int dy, int dz) {
      const std::ptrdiff_t linear = (static_cast<std::ptrdiff_t>(dz) * lat_.h + dy) * lat_.w + dx;
      const double weight = axis[std::abs(dx)] * axis[std::abs(dy)] * axis[std::abs(dz)];
      kernel.push_back({linear, dx, dy, dz, static_cast<float>(weight)});
    });
    const std::vector<int> wrap_x = wrap_table(lat_.w, rx), wrap_y = wrap_table(lat_.h, ry),
                           wrap_z = wrap_table(lat_.d, rz);
    // slot[p]: the shell index of pixel p, or kNone.
    std::vector<std::uint32_t> slot(lat_.n, kNone);
    for (std::size_t i = 0; i < shell.size(); ++i) slot[shell[i]] = static_cast<std::uint32_t>(i);
    std::vector<float> energy(shell.size(), 0.0f);
    std::vector<char> taken(shell.size(), 0);
    auto splat = [&](std::uint32_t p) {
      const int x = static_cast<int>(p % lat_.w);
      const int y = static_cast<int>((p / lat_.w) % lat_.h);
      const int z = static_cast<int>(p / (static_cast<std::size_t>(lat_.w) * lat_.h));
      if (x >= rx && x + rx < lat_.w && y >= ry && y + ry < lat_.h && z >= rz && z + rz < lat_.d) {
        for (const Near& k : kernel) {
          const std::uint32_t i = slot[static_cast<std::size_t>(p + k.linear)];
          if (i != kNone) energy[i] += k.weight;
        }
        return;
      }
      for (const Near& k : kernel) {
        const std::size_t q =
            (static_cast<std::size_t>(wrap_z[z + k.dz + rz]) * lat_.h + wrap_y[y + k.dy + ry]) *
                lat_.w +
            wrap_x[x + k.dx + rx];
        if (slot[q] != kNone) energy[slot[q]] += k.weight;
      }
    };
    if (params_.threads == 1) {
      for (std::uint32_t p : ranked) {
        tick();
        splat(p);
      }
    } else {
      // The image rows shared by the threads: each adds the splats of the ranked pixels in their
      // order, as one thread would, but only into the shell pixels of its own rows.
      const auto row_of = [&](int y, int z) { return static_cast<std::size_t>(z) * lat_.h + y; };
      const ProgressCallback report = [&](double) { return !progress_ || progress_(fraction_); };
      const bool flat = lat_.dim == 2;
      detail::parallel_for(
          params_.threads, static_cast<std::size_t>(lat_.h) * lat_.d, report, kCancelled,
          [&](std::size_t begin, std::size_t end, const detail::Steps& step) {
            // The part's rows as a span of rows (2D) or of whole slices (3D), for a quick test
            // of the kernels that reach it; the offsets are filtered by row where they may not.
            const int axis = flat ? lat_.h : lat_.d, reach = flat ? ry : rz;
            const int lo = static_cast<int>(flat ? begin : begin / lat_.h),
                      hi = static_cast<int>(flat ? end - 1 : (end - 1) / lat_.h);
            for (std::size_t i = 0; i < ranked.size(); ++i) {
              if (i % kStepsPerReport == 0 && !step.poll()) return;
              const std::uint32_t p = ranked[i];
              const int x = static_cast<int>(p % lat_.w);
              const int y = static_cast<int>((p / lat_.w) % lat_.h);
              const int z = static_cast<int>(p / (static_cast<std::size_t>(lat_.w) * lat_.h));
              const int c = flat ? y : z;
              if (circular_gap(c, lo, hi, axis) > reach) continue;
              const std::int64_t first = flat ? y - ry : std::int64_t{z - rz} * lat_.h;
              const std::int64_t last = flat ? y + ry : std::int64_t{z + rz + 1} * lat_.h - 1;
              if (first >= static_cast<std::int64_t>(begin) &&
                  last < static_cast<std::int64_t>(end)) {
                splat(p);  // every row the kernel reaches is the part's
                continue;
              }
              for (const Near& k : kernel) {
                const int qy = wrap_y[y + k.dy + ry], qz = wrap_z[z + k.dz + rz];
                const std::size_t row = row_of(qy, qz);
                if (row - begin >= end - begin) continue;
                const std::uint32_t slot_q = slot[row * lat_.w + wrap_x[x + k.dx + rx]];
                if (slot_q != kNone) energy[slot_q] += k.weight;
              }
            }
            for (std::size_t row = begin; row < end && step();) ++row;
          });
    }
    struct Entry {
      std::uint64_t tie;  // distinct per pixel, so the order of the pops is fixed
      float energy;
      std::uint32_t index;
      bool operator<(const Entry& o) const {  // the least energy on top
        return energy != o.energy ? energy > o.energy : tie > o.tie;
      }
    };
    const std::uint64_t key = derive_seed(params_.seed, 2);
    // One entry per pixel at any time (a stale one is popped before its replacement is pushed),
    // so the heap never outgrows its first size.
    std::vector<Entry> entries;
    entries.reserve(shell.size());
    for (std::uint32_t i = 0; i < shell.size(); ++i) {
      entries.push_back({mix64(key ^ shell[i]), energy[i], i});
    }
    std::priority_queue<Entry> heap(std::less<Entry>(), std::move(entries));
    std::vector<std::uint32_t> order;
    order.reserve(shell.size());
    while (!heap.empty()) {
      tick();
      const Entry top = heap.top();
      heap.pop();
      if (taken[top.index]) continue;
      if (top.energy != energy[top.index]) {
        heap.push({top.tie, energy[top.index], top.index});
        continue;
      }
      taken[top.index] = 1;
      order.push_back(shell[top.index]);
      splat(shell[top.index]);
    }
    return order;
  }

  struct Offset {
    int dx, dy, dz;
    std::ptrdiff_t linear;
    float weight;
  };

  // Ties between equal energies are broken by a hash of the pixel index (keyed by the seed):
  // random, and free of storage.
  bool less(std::uint32_t a, std::uint32_t b) const {
    if (b == kNone) return a != kNone;
    if (a == kNone) return false;
    if (energy_[a] != energy_[b]) return energy_[a] < energy_[b];
    return mix64(tie_key_ ^ a) < mix64(tie_key_ ^ b);
  }

  void void_and_cluster(std::uint32_t next) {
    for (const detail::MaskStage& stage : kernel_.stages) {
      const double end = std::ceil(stage.until * static_cast<double>(lat_.n));
      const auto until = static_cast<std::uint32_t>(std::min<double>(end, lat_.n));
      if (next < until) next = fill(stage, next, until);
    }
  }

  // Fills ranks next .. until-1 with the stage's kernel, starting from the energies of every
  // pixel ranked so far. Returns `until`.
  std::uint32_t fill(const detail::MaskStage& stage, std::uint32_t next, std::uint32_t until) {
    const double sigma = stage.sigma;
    const double cutoff2 = stage.cutoff * stage.cutoff;
    const int reach_xy = static_cast<int>(std::floor(stage.cutoff));
    const int reach_z = lat_.dim == 3 ? reach_xy : 0;
    std::vector<Offset> offsets;
    for (int dz = -reach_z; dz <= reach_z; ++dz) {
      for (int dy = -reach_xy; dy <= reach_xy; ++dy) {
        for (int dx = -reach_xy; dx <= reach_xy; ++dx) {
          const double d2 = static_cast<double>(dx) * dx + dy * dy + dz * dz;
          if (d2 > cutoff2) continue;
          const auto weight = static_cast<float>(detail::plain_exp(-d2 / (2 * sigma * sigma)));
          const std::ptrdiff_t linear =
              (static_cast<std::ptrdiff_t>(dz) * lat_.h + dy) * lat_.w + dx;
          offsets.push_back({dx, dy, dz, linear, weight});
        }
      }
    }
    const std::vector<int> wrap_x = wrap_table(lat_.w, reach_xy),
                           wrap_y = wrap_table(lat_.h, reach_xy),
                           wrap_z = wrap_table(lat_.d, reach_z);

    // Blocks of 64 pixels: small enough to rescan, few enough for a shallow tree.
    const int bw = lat_.dim == 3 ? 4 : 8, bh = bw, bd = lat_.dim == 3 ? 4 : 1;
    const int shift_xy = lat_.dim == 3 ? 2 : 3, shift_z = lat_.dim == 3 ? 2 : 0;  // log2 of those
    const int nbx = (lat_.w + bw - 1) / bw, nby = (lat_.h + bh - 1) / bh,
              nbz = (lat_.d + bd - 1) / bd;
    const std::size_t blocks = static_cast<std::size_t>(nbx) * nby * nbz;
    std::size_t leaves = 1;
    while (leaves < blocks) leaves *= 2;

    // With threads, each part clears its own rows below once the energies exist (every stage
    // after the first).
    const bool clear_in_parts = params_.threads > 1 && energy_.size() == lat_.n;
    if (!clear_in_parts) energy_.assign(lat_.n, 0.0f);
    tie_key_ = derive_seed(params_.seed, 1);
    const auto block_row_of = [&](int y, int z) {
      return static_cast<std::size_t>(z / bd) * nby + y / bh;
    };
    auto splat = [&](std::uint32_t p, auto&& on_pixel) {
      const int x = static_cast<int>(p % lat_.w);
      const int y = static_cast<int>((p / lat_.w) % lat_.h);
      const int z = static_cast<int>(p / (static_cast<std::size_t>(lat_.w) * lat_.h));
      const bool inside = x >= reach_xy && x + reach_xy < lat_.w && y >= reach_xy &&
                          y + reach_xy < lat_.h && z >= reach_z && z + reach_z < lat_.d;
      if (inside) {
        for (const Offset& o : offsets) {
          on_pixel(static_cast<std::uint32_t>(p + o.linear), x + o.dx, y + o.dy, z + o.dz,
                   o.weight);
        }
      } else {
        for (const Offset& o : offsets) {
          const int qx = wrap_x[x + o.dx + reach_xy], qy = wrap_y[y + o.dy + reach_xy],
                    qz = wrap_z[z + o.dz + reach_z];
          on_pixel(static_cast<std::uint32_t>(
                       (static_cast<std::size_t>(qz) * lat_.h + qy) * lat_.w + qx),
                   qx, qy, qz, o.weight);
        }
      }
    };
    std::vector<std::uint32_t> block_min(blocks, kNone);
    std::vector<std::uint32_t> tree(2 * leaves, kNone);
    auto block_of = [&](int x, int y, int z) {
      return (static_cast<std::size_t>(z >> shift_z) * nby + (y >> shift_xy)) * nbx +
             (x >> shift_xy);
    };
    // The pixel of least energy in block b (kNone when every pixel is set).
    auto scan = [&](std::size_t b) {
      const int bx = static_cast<int>(b % nbx), by = static_cast<int>((b / nbx) % nby),
                bz = static_cast<int>(b / (static_cast<std::size_t>(nbx) * nby));
      std::uint32_t best = kNone;
      float best_energy = std::numeric_limits<float>::infinity();
      for (int z = bz * bd; z < std::min(lat_.d, bz * bd + bd); ++z) {
        for (int y = by * bh; y < std::min(lat_.h, by * bh + bh); ++y) {
          const std::size_t row = (static_cast<std::size_t>(z) * lat_.h + y) * lat_.w;
          for (int x = bx * bw; x < std::min(lat_.w, bx * bw + bw); ++x) {
            const auto q = static_cast<std::uint32_t>(row + x);
            const float e = energy_[q];
            if (e < best_energy || (e == best_energy &&
                                    e != std::numeric_limits<float>::infinity() && less(q, best))) {
              best = q;
              best_energy = e;
            }
          }
        }
      }
      return best;
    };
    const auto merge = [&](std::size_t node) {
      const std::uint32_t a = tree[2 * node], c = tree[2 * node + 1];
      tree[node] = less(c, a) ? c : a;
    };
    auto rescan = [&](std::size_t b) {
      block_min[b] = scan(b);
      std::size_t node = leaves + b;
      tree[node] = block_min[b];
      for (node /= 2; node >= 1; node /= 2) merge(node);
    };

    // The starting energies and block minima, the rows of blocks shared by the threads. Each
    // thread adds the splats of the set pixels in index order, as one thread would, but only
    // into its own rows: every pixel gets the same sums in the same order for any count.
    const auto block_rows = static_cast<std::size_t>(nby) * nbz;
    const auto image_rows = static_cast<std::size_t>(lat_.h) * lat_.d;
    const ProgressCallback report = [&](double) { return !progress_ || progress_(fraction_); };
    // The block row of each image row, for the threads' filter.
    std::vector<std::uint32_t> block_row_at;
    if (params_.threads > 1) {
      block_row_at.resize(image_rows);
      for (std::size_t row = 0; row < image_rows; ++row) {
        block_row_at[row] = static_cast<std::uint32_t>(
            block_row_of(static_cast<int>(row % lat_.h), static_cast<int>(row / lat_.h)));
      }
    }
    // One thread: the plain loops (the shared form below costs the one-thread mask a few per
    // cent more instructions); the same sums in the same order.
    if (params_.threads == 1) {
      for (std::uint32_t p = 0; p < lat_.n; ++p) {
        if (mask_.rank[p] == kNone) continue;
        splat(p, [&](std::uint32_t q, int, int, int, float weight) { energy_[q] += weight; });
      }
      for (std::uint32_t p = 0; p < lat_.n; ++p) {
        if (mask_.rank[p] != kNone) energy_[p] = std::numeric_limits<float>::infinity();
      }
      for (std::size_t b = 0; b < blocks; ++b) block_min[b] = scan(b);
    } else {
      detail::parallel_for(
          params_.threads, block_rows, report, kCancelled,
          [&](std::size_t begin, std::size_t end, const detail::Steps& step) {
            const bool whole = begin == 0 && end == block_rows;
            const auto for_each_row = [&](auto&& fn) {  // the image rows of block rows [begin, end)
              for (std::size_t r = begin; r < end; ++r) {
                const int by = static_cast<int>(r % nby), bz = static_cast<int>(r / nby);
                for (int z = bz * bd; z < std::min(lat_.d, bz * bd + bd); ++z) {
                  for (int y = by * bh; y < std::min(lat_.h, by * bh + bh); ++y) {
                    fn((static_cast<std::size_t>(z) * lat_.h + y) * lat_.w);
                  }
                }
              }
            };
            if (clear_in_parts) {
              for_each_row([&](std::size_t first) {
                std::fill_n(energy_.begin() + static_cast<std::ptrdiff_t>(first), lat_.w, 0.0f);
              });
            }
            for (std::size_t row = 0; row < image_rows; ++row) {
              const int y = static_cast<int>(row % lat_.h), z = static_cast<int>(row / lat_.h);
              if (!step.poll()) return;
              if (!whole && !reaches(y, z, reach_xy, reach_z, begin, end, block_row_of, lat_))
                continue;
              const std::size_t first = row * lat_.w;
              for (std::size_t p = first; p < first + lat_.w; ++p) {
                if (mask_.rank[p] == kNone) continue;
                if (whole) {
                  splat(static_cast<std::uint32_t>(p), [&](std::uint32_t q, int, int, int,
                                                           float weight) { energy_[q] += weight; });
                  continue;
                }
                splat(static_cast<std::uint32_t>(p), [&](std::uint32_t q, int, int qy, int qz,
                                                         float weight) {
                  const std::size_t r = block_row_at[static_cast<std::size_t>(qz) * lat_.h + qy];
                  if (r - begin < end - begin) energy_[q] += weight;
                });
              }
            }
            for (std::size_t r = begin; r < end && step(); ++r) {
              // A set pixel never competes: +inf stays +inf under the additions below.
              const int by = static_cast<int>(r % nby), bz = static_cast<int>(r / nby);
              for (int z = bz * bd; z < std::min(lat_.d, bz * bd + bd); ++z) {
                for (int y = by * bh; y < std::min(lat_.h, by * bh + bh); ++y) {
                  const std::size_t first = (static_cast<std::size_t>(z) * lat_.h + y) * lat_.w;
                  for (std::size_t p = first; p < first + lat_.w; ++p) {
                    if (mask_.rank[p] != kNone) energy_[p] = std::numeric_limits<float>::infinity();
                  }
                }
              }
              for (std::size_t b = r * nbx; b < (r + 1) * nbx; ++b) block_min[b] = scan(b);
            }
          });
    }
    // The tree bottom up: the values a rescan of every block in turn would leave.
    for (std::size_t b = 0; b < blocks; ++b) tree[leaves + b] = block_min[b];
    for (std::size_t node = leaves; node-- > 1;) merge(node);

    const auto merge_in = [&](std::vector<std::uint32_t>& t, std::size_t node) {
      const std::uint32_t a = t[2 * node], c = t[2 * node + 1];
      t[node] = less(c, a) ? c : a;
    };
    // Slabs of rows, in 2D only, each at least 8 boxes (2 * reach) high, so that the rows near
    // an edge are at most a quarter of a slab (the deferrals they start can spread further in
    // rounds dense enough on small images). (In 3D the 2 * reach box holds
    // some 5000 pixels and slabs of slices are too thin: the deferrals cost more than the
    // threads save.)
    const std::size_t slabs = slab_count(lat_, params_.threads, reach_xy);
    if (slabs > 1) {
      SlabRun run{1,
                  bh,
                  static_cast<std::size_t>(nby),
                  static_cast<std::size_t>(nbx),
                  2 * reach_xy,
                  0,
                  std::vector<Slab>(slabs)};
      return fill_slabs(run, next, until, block_min, scan, splat, block_of, merge_in);
    }

    std::vector<std::size_t> dirty;
    const std::size_t total = lat_.n;
    for (; next < until; ++next) {
      fraction_ = static_cast<double>(next) / static_cast<double>(total);
      tick();
      const std::uint32_t p = tree[1];
      mask_.rank[p] = next;
      dirty.clear();
      splat(p, [&](std::uint32_t q, int qx, int qy, int qz, float weight) {
        energy_[q] += weight;
        const std::size_t b = block_of(qx, qy, qz);
        if (block_min[b] == q && std::find(dirty.begin(), dirty.end(), b) == dirty.end()) {
          dirty.push_back(b);
        }
      });
      energy_[p] = std::numeric_limits<float>::infinity();
      for (std::size_t b : dirty) rescan(b);
    }
    return until;
  }

  // The threads' void-and-cluster: the image cut into slabs of block layers (rows in 2D, slices
  // in 3D), one per thread. The ranking is exactly the one thread's, because a pixel's rank
  // depends only on the order of the picks near it:
  // - Picks come in strictly increasing (energy, tie) order, since energies only grow. So the
  //   ranks are the picks sorted by the key each had when it was picked.
  // - A pixel p whose key is below that of every unset pixel within 2 * reach (the pixels whose
  //   kernels overlap p's) gets no more energy before its pick, and each pixel's energy sums
  //   the same weights in the same order as with one thread, whichever such p goes first.
  // Rounds: each thread picks, in key order up to a common bound H, the pixels of its slab
  // whose 2 * reach box lies inside it (their kernels touch only the slab); a pixel nearer the
  // edge, or within 2 * reach of one so deferred, is deferred. Then the calling thread picks the
  // rest below H in global key order, across the slabs (and a slab's pixels beyond its cap). A
  // stage ends after the round in which it reaches `until` picks: the lowest keys get the ranks,
  // the others stay unset (the next stage recomputes every energy).
  struct Slab {
    int lo = 0, hi = 0;  // pixel coordinates [lo, hi) on the slab axis
    std::size_t b0 = 0, leaves = 1;
    std::vector<std::uint32_t> tree;                        // the tournament over its blocks b0 ..
    std::vector<std::pair<std::uint32_t, float>> deferred;  // pixel, energy set aside
    std::vector<std::pair<float, std::uint32_t>> picks;     // the round's: key energy, pixel
  };
  struct SlabRun {
    int axis;                       // 1 (y) or 2 (z)
    int layer;                      // pixels per block layer on the axis
    std::size_t layers, per_layer;  // block layers, blocks in each
    int reach2_xy, reach2_z;        // 2 * reach: the box of pixels whose kernels overlap
    std::vector<Slab> slabs;
  };

  template <typename Scan, typename Splat, typename BlockOf, typename Merge>
  std::uint32_t fill_slabs(SlabRun& run, std::uint32_t next, std::uint32_t until,
                           std::vector<std::uint32_t>& block_min, const Scan& scan,
                           const Splat& splat, const BlockOf& block_of, const Merge& merge_in) {
    const int side = run.axis == 2 ? lat_.d : lat_.h;
    const int reach2 = run.axis == 2 ? run.reach2_z : run.reach2_xy;
    const std::size_t count = run.slabs.size();
    std::vector<std::uint16_t> slab_of_layer(run.layers);
    for (std::size_t i = 0; i < count; ++i) {
      Slab& slab = run.slabs[i];
      const auto [first, last] = detail::part_range(run.layers, count, i);
      slab.lo = static_cast<int>(first) * run.layer;
      slab.hi = std::min(static_cast<int>(last) * run.layer, side);
      slab.b0 = first * run.per_layer;
      const std::size_t blocks = (last - first) * run.per_layer;
      while (slab.leaves < blocks) slab.leaves *= 2;
      slab.tree.assign(2 * slab.leaves, kNone);
      for (std::size_t b = 0; b < blocks; ++b) slab.tree[slab.leaves + b] = block_min[slab.b0 + b];
      for (std::size_t node = slab.leaves; node-- > 1;) merge_in(slab.tree, node);
      for (std::size_t l = first; l < last; ++l) slab_of_layer[l] = static_cast<std::uint16_t>(i);
    }
    const auto update = [&](std::size_t b) {
      Slab& slab = run.slabs[slab_of_layer[b / run.per_layer]];
      block_min[b] = scan(b);
      std::size_t node = slab.leaves + (b - slab.b0);
      slab.tree[node] = block_min[b];
      for (node /= 2; node >= 1; node /= 2) merge_in(slab.tree, node);
    };
    const auto coordinate = [&](std::uint32_t p) {
      return run.axis == 2 ? static_cast<int>(p / (static_cast<std::size_t>(lat_.w) * lat_.h))
                           : static_cast<int>((p / lat_.w) % lat_.h);
    };
    // Marks (1) or clears (0) the pixels of `slab` within 2 * reach of p.
    std::vector<std::uint8_t> blocked(lat_.n, 0);
    const auto mark = [&](const Slab& slab, std::uint32_t p, std::uint8_t value) {
      const int x = static_cast<int>(p % lat_.w), y = static_cast<int>((p / lat_.w) % lat_.h),
                z = static_cast<int>(p / (static_cast<std::size_t>(lat_.w) * lat_.h));
      const int rz = lat_.dim == 3 ? run.reach2_z : 0, rxy = run.reach2_xy;
      for (int dz = -rz; dz <= rz; ++dz) {
        const int qz = lat_.wrap(z + dz, lat_.d);
        if (run.axis == 2 && (qz < slab.lo || qz >= slab.hi)) continue;
        for (int dy = -rxy; dy <= rxy; ++dy) {
          const int qy = lat_.wrap(y + dy, lat_.h);
          if (run.axis == 1 && (qy < slab.lo || qy >= slab.hi)) continue;
          const std::size_t row = (static_cast<std::size_t>(qz) * lat_.h + qy) * lat_.w;
          for (int dx = -rxy; dx <= rxy; ++dx) blocked[row + lat_.wrap(x + dx, lat_.w)] = value;
        }
      }
    };
    // Picks p: its energy spread (the blocks whose minimum it raised rescanned), p set. The
    // one-thread loop in fill() does the same inline: sharing one lambda made it slower.
    const auto pick = [&](std::uint32_t p, std::vector<std::size_t>& dirty) {
      dirty.clear();
      splat(p, [&](std::uint32_t q, int qx, int qy, int qz, float weight) {
        energy_[q] += weight;
        const std::size_t b = block_of(qx, qy, qz);
        if (block_min[b] == q && std::find(dirty.begin(), dirty.end(), b) == dirty.end()) {
          dirty.push_back(b);
        }
      });
      energy_[p] = std::numeric_limits<float>::infinity();
      for (std::size_t b : dirty) update(b);
    };
    const auto global_min = [&] {
      std::uint32_t best = kNone;
      for (const Slab& slab : run.slabs) {
        if (less(slab.tree[1], best)) best = slab.tree[1];
      }
      return best;
    };
    const auto key_less = [&](const std::pair<float, std::uint32_t>& a,
                              const std::pair<float, std::uint32_t>& b) {
      if (a.first != b.first) return a.first < b.first;
      return mix64(tie_key_ ^ a.second) < mix64(tie_key_ ^ b.second);
    };

    const float inf = std::numeric_limits<float>::infinity();
    float step = 1e-3f;
    std::vector<std::size_t> caller_dirty;
    for (Slab& slab : run.slabs) {
      slab.picks.reserve(kSlabRoundCap);
      slab.deferred.reserve(kSlabRoundCap);
    }
    // The ranks of a round: the slabs' picks (each slab's in key order) merged with the calling
    // thread's (in key order too) as they come, so that no list of the round's picks is kept.
    using Key = std::pair<float, std::uint32_t>;
    std::vector<std::size_t> merged(count);  // per slab, its picks ranked so far
    const auto head_after = [&](const std::pair<Key, std::size_t>& a,
                                const std::pair<Key, std::size_t>& b) {
      return key_less(b.first, a.first);
    };
    std::priority_queue<std::pair<Key, std::size_t>, std::vector<std::pair<Key, std::size_t>>,
                        decltype(head_after)>
        heads(head_after);
    std::size_t picked = 0;  // this round's picks, ranked or left beyond `until`
    const auto assign = [&](std::uint32_t p) {
      ++picked;
      if (next < until) mask_.rank[p] = next++;  // the stage's last round may go beyond it
    };
    // Ranks the slabs' picks below `key` (all of them when null).
    const auto rank_slab_picks = [&](const Key* key) {
      while (!heads.empty() && (!key || key_less(heads.top().first, *key))) {
        const std::size_t i = heads.top().second;
        heads.pop();
        assign(run.slabs[i].picks[merged[i]].second);
        if (++merged[i] < run.slabs[i].picks.size())
          heads.emplace(run.slabs[i].picks[merged[i]], i);
      }
    };
    const ProgressCallback report = [&](double) { return !progress_ || progress_(fraction_); };
    while (next < until) {
      const std::uint32_t lowest = global_min();
      const float h = std::max(energy_[lowest] + step, std::nextafter(energy_[lowest], inf));
      detail::parallel_for(
          static_cast<int>(count), count, report, kCancelled,
          [&](std::size_t begin, std::size_t end, const detail::Steps& steps) {
            std::vector<std::size_t> dirty;
            for (std::size_t i = begin; i < end && steps(); ++i) {
              Slab& slab = run.slabs[i];
              // Stopping at the cap is safe: the calling thread picks the rest below H.
              for (std::uint32_t p; (p = slab.tree[1]) != kNone && energy_[p] < h &&
                                    slab.picks.size() + slab.deferred.size() < kSlabRoundCap;) {
                const int c = coordinate(p);
                if (blocked[p] || c - reach2 < slab.lo || c + reach2 >= slab.hi) {
                  slab.deferred.emplace_back(p, energy_[p]);
                  energy_[p] = inf;  // out of the slab's order until the calling thread's turn
                  mark(slab, p, 1);
                  const std::size_t b = block_of(
                      static_cast<int>(p % lat_.w), static_cast<int>((p / lat_.w) % lat_.h),
                      static_cast<int>(p / (static_cast<std::size_t>(lat_.w) * lat_.h)));
                  update(b);
                  continue;
                }
                slab.picks.emplace_back(energy_[p], p);
                pick(p, dirty);
              }
            }
          });
      // The calling thread: the deferred pixels back, then everything below H in key order.
      for (Slab& slab : run.slabs) {
        for (const auto& [p, e] : slab.deferred) {
          energy_[p] = e;
          mark(slab, p, 0);
        }
        for (const auto& [p, e] : slab.deferred) {
          update(block_of(static_cast<int>(p % lat_.w), static_cast<int>((p / lat_.w) % lat_.h),
                          static_cast<int>(p / (static_cast<std::size_t>(lat_.w) * lat_.h))));
        }
        slab.deferred.clear();
      }
      picked = 0;
      for (std::size_t i = 0; i < count; ++i) {
        merged[i] = 0;
        if (!run.slabs[i].picks.empty()) heads.emplace(run.slabs[i].picks.front(), i);
      }
      for (std::uint32_t p; (p = global_min()) != kNone && energy_[p] < h;) {
        tick();
        const Key key{energy_[p], p};
        rank_slab_picks(&key);
        assign(p);
        pick(p, caller_dirty);
      }
      rank_slab_picks(nullptr);
      for (Slab& slab : run.slabs) slab.picks.clear();
      fraction_ = static_cast<double>(next) / static_cast<double>(lat_.n);
      const double fit = kRoundPicks * static_cast<double>(count) /
                         std::max<double>(1.0, static_cast<double>(picked));
      step = static_cast<float>(step * std::clamp(fit, 0.5, 2.0));
      if (global_min() == kNone) break;
    }
    return until;
  }

  const ThresholdParams& params_;
  detail::MaskKernel kernel_;
  const ProgressCallback& progress_;
  // Progress (tick()): the fraction of pixels ranked by void-and-cluster so far, and a count of
  // steps, so that every stage reports every kStepsPerReport steps (a step is one pixel
  // visited, splatted or ranked: well under a millisecond for a few thousand).
  static constexpr std::uint64_t kStepsPerReport = 4096;
  double fraction_ = 0;
  std::uint64_t steps_ = 0;

  static constexpr const char* kCancelled = "mask generation cancelled";
  void tick() {
    if (++steps_ % kStepsPerReport == 0 && progress_ && !progress_(fraction_)) {
      throw Error(ErrorCode::cancelled, "", kCancelled);
    }
  }
  Xoshiro256pp rng_;
  Lattice lat_;
  ThresholdMask mask_;
  std::vector<float> energy_;
  std::uint64_t tie_key_ = 0;
};

}  // namespace

void ThresholdParams::validate() const {
  if (dimension != 2 && dimension != 3) {
    throw Error(ErrorCode::invalid_argument, "dimension", "dimension: must be 2 or 3");
  }
  double pixels = 1;
  for (int axis = 0; axis < dimension; ++axis) {
    if (size[axis] < 1 || size[axis] > kMaxImageSide) {
      throw Error(ErrorCode::invalid_argument, "size[" + std::to_string(axis) + "]",
                  "size[" + std::to_string(axis) + "]: a mask needs 1 to 65536 pixels per axis");
    }
    pixels *= size[axis];
  }
  if (pixels > 2147483648.0) {
    throw Error(ErrorCode::invalid_argument, "size", "size: a mask holds at most 2^31 pixels");
  }
  validate_threads(threads);
  if (!(radius == 0 || (std::isfinite(radius) && radius > 1))) {
    throw Error(ErrorCode::invalid_argument, "radius",
                "radius: a threshold mask needs R > 1 (at R <= 1 every pixel is in the set)");
  }
}

namespace detail {
// Measured at 256^2 over seeds 1-3 with pdsanalyze's metrics (LF_half at f = 0.1, 0.25, 0.5,
// 0.75, 0.9): one sigma of 1.5 throughout gives 0.055 0.078 0.262 0.096 0.077 (mean 0.114); a
// smaller sigma helps near half density (sigma 1.0: 0.118 at f = 0.5) but loosens the sparse
// levels (0.068 at f = 0.1), and sigma >= 1.7 lets minority pixels touch at f = 0.1 and 0.9. So
// the kernel narrows towards half density, where the minority spacing is smallest, and widens
// again beyond: mean 0.084, no touching pixels at 0.1 and 0.9. Cutoffs are >= 3 sigma (the
// first stage's must also exceed kDefaultMaskRadius, see the top of this file).
// The swap pass then takes the grey-value band from about 0.0006 to 0.0002 at every size
// (64^2-512^2), LF_half moving by at most 0.002; a reach of 2 leaves it at 0.0004, and without
// the levels' term (swap_levels 0) LF_half at 0.25-0.75 nearly doubles.
// In 3D the minority spacing at f is f^(-1/3), closer than in 2D: at 64^3 the schedule with
// every sigma times 0.8 gives LF_half (3D periodogram) 0.042 0.050 0.081 0.055 0.054 against
// 0.037 0.055 0.093 0.065 0.049 and fewer touching pixels (26 neighbours, and 8 in z slices);
// the 2D swap reach of 3 is 342 candidates there, so 3D swaps reach 1.
MaskKernel default_mask_kernel(int dimension) {
  MaskKernel k;
  if (dimension == 3) {
    k.stages = {{0.15, 1.2, 3.6},
                {0.3, 1.04, 3.12},
                {0.7, 0.84, 3.01},
                {0.85, 1.04, 3.12},
                {1.0, 1.2, 3.6}};
    k.swap_reach = 1;
  } else {
    k.stages = {
        {0.15, 1.5, 4.5}, {0.3, 1.3, 4.0}, {0.7, 1.05, 3.5}, {0.85, 1.3, 4.0}, {1.0, 1.5, 4.5}};
    k.swap_reach = 3;
  }
  k.swap_passes = 1;
  return k;
}

ThresholdMask threshold_mask(const ThresholdParams& params, const MaskKernel& kernel,
                             const ProgressCallback& progress) {
  params.validate();
  return Builder(params, kernel, progress).build();
}
}  // namespace detail

ThresholdMask threshold_mask(const ThresholdParams& params, const ProgressCallback& progress) {
  return detail::threshold_mask(params, detail::default_mask_kernel(params.dimension), progress);
}

// The most bytes Builder holds at once, phase by phase, from what each allocates (n pixels, P
// pixels in the lattice passes, each pass's vector shrunk when it ends):
// - lattice passes: ranks (4n), marks (1n), the shuffled order (4n), the earlier passes and the
//   accepted pixels, which may hold 3x their size while growing (12P);
// - sparse levels, choosing the subsets: ranks, marks, the passes and the shells (4P each), the
//   level being split and its shuffled copy (4P each), the subset and the shell growing (12P);
// - sparse levels, ranking a shell (fill_shell()): ranks, marks and the shell slots (4n each),
//   the passes, the shells and the ranked pixels (4P each), per shell pixel 25 bytes (energy,
//   taken flag, heap entry, order and its copy returned), the widest kernel (24 bytes an
//   offset) and the wrap tables;
// - void-and-cluster, per stage (marks, passes and shells freed): ranks and energies (4n each),
//   the block minima and the tree over them, the kernel (grown by push_back: 3x) and, with
//   threads, the block row of each image row; with slabs (2D), the blocked flags (1n), each
//   slab's tree, its picks and deferrals (kSlabRoundCap each) and the merge's cursors and heads;
// - the swap pass (energies freed): ranks and the field's sums (4n each), one line of an axis,
//   the two kernels and the candidates (32 bytes an offset), the wrap tables, the tile order
//   and, per thread, the candidates' pixels;
// - the final repair (2D): ranks (4n) and the pixel of each rank from about 0.8 N (under 1n),
//   below every phase before it, so it adds nothing to the peak.
// P is bounded by packing: the pixels of all passes lie at least min(R, kDefaultMaskRadius)
// apart, so balls of half that radius around them are disjoint on the torus and fill at most
// the densest packing's share of it (pi / sqrt(12) in 2D, pi / sqrt(18) in 3D).
namespace detail {
double estimated_peak_bytes(const ThresholdParams& params, const MaskKernel& kernel) {
  Lattice lat;
  lat.dim = params.dimension;
  lat.w = params.size[0];
  lat.h = params.size[1];
  lat.d = params.dimension == 3 ? params.size[2] : 1;
  const double n = static_cast<double>(lat.w) * lat.h * lat.d;
  const double top = params.radius > 0 ? params.radius : kDefaultMaskRadius;
  const double half = std::min(top, kDefaultMaskRadius) / 2;
  const double pi = 3.14159265358979323846;
  const double ball = lat.dim == 3 ? 4 * pi / 3 * half * half * half : pi * half * half;
  const double packing = lat.dim == 3 ? pi / std::sqrt(18.0) : pi / std::sqrt(12.0);
  const double points = std::min(n, packing * n / ball);
  const double rows = static_cast<double>(lat.h) * lat.d;
  const double threads = params.threads;
  // Each parallel_for part: its thread, its exception slot and a body's few dirty blocks; and
  // the vectors of a few dozen entries (radii, the stage list, callbacks).
  const double per_thread = 256;
  const double small = 16 << 10;

  const double passes = 9 * n + 12 * points;
  const double subsets = 5 * n + 28 * points;
  // The widest shell kernel: sigma at its cap (sigma grows with the shell's radius).
  const ShellKernel widest = shell_kernel_shape(lat, kMaxShellSigma / kShellSigma);
  const double wrap_tables =
      4.0 * (lat.w + lat.h + lat.d + 2 * (widest.rx + widest.ry + widest.rz));
  const double shells = 9 * n + 12 * points + 25 * points +
                        24.0 * static_cast<double>(shell_kernel_size(widest)) + wrap_tables;
  double peak = std::max({passes, subsets, shells});

  const int bw = lat.dim == 3 ? 4 : 8, bd = lat.dim == 3 ? 4 : 1;
  const std::size_t nbx = (lat.w + bw - 1) / bw, nby = (lat.h + bw - 1) / bw,
                    nbz = (lat.d + bd - 1) / bd;
  const std::size_t blocks = nbx * nby * nbz;
  const auto leaves_of = [](std::size_t count) {
    std::size_t leaves = 1;
    while (leaves < count) leaves *= 2;
    return static_cast<double>(leaves);
  };
  for (const MaskStage& stage : kernel.stages) {
    const int reach = static_cast<int>(std::floor(stage.cutoff));
    const double box = std::pow(2.0 * reach + 1, lat.dim);
    double bytes = 8 * n + 4.0 * static_cast<double>(blocks) + 8 * leaves_of(blocks) +
                   3 * 32 * box + 4.0 * (lat.w + lat.h + lat.d + 6 * reach) + per_thread * threads;
    if (params.threads > 1) bytes += 4 * rows;
    const std::size_t slabs = slab_count(lat, params.threads, reach);
    if (slabs > 1) {
      bytes += n + 2.0 * static_cast<double>(nby) + 24.0 * static_cast<double>(slabs);
      for (std::size_t i = 0; i < slabs; ++i) {
        const auto [first, last] = part_range(nby, slabs, i);
        bytes += 8 * leaves_of((last - first) * nbx) + 2 * 8.0 * kSlabRoundCap;
      }
    }
    peak = std::max(peak, bytes);
  }
  if (kernel.swap_passes > 0) {
    // Each kernel's square (reserved whole), as swap_pass() cuts it.
    const auto box = [&](double sigma) {
      const int r =
          std::min({static_cast<int>(std::floor(3 * sigma)), (lat.w - 1) / 2, (lat.h - 1) / 2});
      const int rz = lat.dim == 3 ? std::min(r, (lat.d - 1) / 2) : 0;
      return static_cast<double>(2 * r + 1) * (2 * r + 1) * (2 * rz + 1);
    };
    const double side = std::max({lat.w, lat.h, lat.d});
    const double offsets = 2 * box(kernel.swap_sigma) + box(kernel.swap_level_sigma);
    const double reach = std::floor(3 * std::max(kernel.swap_sigma, kernel.swap_level_sigma));
    // Each part of the bands: its thread and the candidates' pixels.
    const double candidates = std::pow(2.0 * kernel.swap_reach + 1, lat.dim);
    peak =
        std::max(peak, 8 * n + 4 * side + 32 * offsets + 4.0 * (lat.w + lat.h + lat.d + 6 * reach) +
                           256 + (per_thread + 8 * candidates) * threads);
  }
  return peak + small;
}
}  // namespace detail

double estimated_peak_bytes(const ThresholdParams& params) {
  return detail::estimated_peak_bytes(params, detail::default_mask_kernel(params.dimension));
}

}  // namespace pdsgen
