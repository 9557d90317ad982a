// Threshold masks from the core: every pixel a distinct rank, the --radius level an exact
// maximal Poisson-disk set on the lattice, determinism, and the mask quality targets as
// regression bounds on fixed seeds.
#include <catch2/catch.hpp>
#include <cmath>
#include <vector>

#include "mask_metrics.h"
#include "pdsgen/error.h"
#include "pdsgen/mask.h"
#include "pdsgen/mask_kernel.h"

using pdsgen::ThresholdParams;

namespace {

ThresholdParams params(int dimension, int w, int h, int d, double radius = 0,
                       std::uint64_t seed = 1) {
  ThresholdParams p;
  p.dimension = dimension;
  p.size = {w, h, d};
  p.radius = radius;
  p.seed = seed;
  return p;
}

bool is_permutation(const std::vector<std::uint32_t>& rank) {
  std::vector<char> seen(rank.size(), 0);
  for (std::uint32_t r : rank) {
    if (r >= rank.size() || seen[r]) return false;
    seen[r] = 1;
  }
  return true;
}

// Squared torus distance between pixels a and b.
double distance2(const pdsgen::PixelGrid& grid, std::size_t a, std::size_t b) {
  const int w = grid.size[0], h = grid.size[1];
  const int ca[3] = {static_cast<int>(a % w), static_cast<int>(a / w % h),
                     static_cast<int>(a / (static_cast<std::size_t>(w) * h))};
  const int cb[3] = {static_cast<int>(b % w), static_cast<int>(b / w % h),
                     static_cast<int>(b / (static_cast<std::size_t>(w) * h))};
  double sum = 0;
  for (int axis = 0; axis < grid.dimension; ++axis) {
    int d = std::abs(ca[axis] - cb[axis]);
    d = std::min(d, grid.size[axis] - d);
    sum += static_cast<double>(d) * d;
  }
  return sum;
}

}  // namespace

TEST_CASE("threshold masks are permutations for any size, 2D and 3D") {
  const ThresholdParams cases[] = {params(2, 1, 1, 1),        params(2, 7, 5, 1),
                                   params(2, 64, 48, 1),      params(2, 33, 17, 1, 5),
                                   params(2, 40, 40, 1, 1.5), params(3, 9, 7, 5),
                                   params(3, 16, 16, 16, 4),  params(3, 3, 1, 2)};
  for (const ThresholdParams& p : cases) {
    INFO(p.size[0] << "x" << p.size[1] << "x" << p.size[2] << " radius " << p.radius);
    const pdsgen::ThresholdMask mask = pdsgen::threshold_mask(p);
    CHECK(mask.rank.size() == mask.grid.pixels());
    CHECK(is_permutation(mask.rank));
  }
}

TEST_CASE("the radius level of a threshold mask is exactly a maximal lattice Poisson-disk set") {
  const ThresholdParams cases[] = {params(2, 48, 40, 1, 4), params(2, 64, 64, 1, 6.5),
                                   params(2, 50, 30, 1, 0), params(3, 16, 14, 12, 3.5)};
  for (const ThresholdParams& p : cases) {
    const pdsgen::ThresholdMask mask = pdsgen::threshold_mask(p);
    const double r = p.radius > 0 ? p.radius : pdsgen::kDefaultMaskRadius;
    CHECK(mask.radius == r);
    std::vector<std::size_t> set;
    for (std::size_t i = 0; i < mask.rank.size(); ++i) {
      if (mask.rank[i] < mask.radius_level) set.push_back(i);
    }
    REQUIRE(set.size() == mask.radius_level);
    REQUIRE(set.size() > 1);
    INFO("radius " << r << ", " << set.size() << " pixels");
    // All pairs at least R apart.
    double closest = INFINITY;
    for (std::size_t a = 0; a < set.size(); ++a) {
      for (std::size_t b = a + 1; b < set.size(); ++b) {
        closest = std::min(closest, distance2(mask.grid, set[a], set[b]));
      }
    }
    CHECK(closest >= r * r);
    // Maximal: every pixel has a set pixel within < R (so no pixel could be added).
    std::size_t uncovered = 0;
    for (std::size_t i = 0; i < mask.rank.size(); ++i) {
      bool covered = false;
      for (std::size_t s : set) {
        if (distance2(mask.grid, i, s) < r * r) {
          covered = true;
          break;
        }
      }
      uncovered += !covered;
    }
    CHECK(uncovered == 0);
  }
}

TEST_CASE("threshold masks are deterministic and differ between seeds") {
  const pdsgen::ThresholdMask a = pdsgen::threshold_mask(params(2, 40, 24, 1, 0, 9));
  const pdsgen::ThresholdMask b = pdsgen::threshold_mask(params(2, 40, 24, 1, 0, 9));
  const pdsgen::ThresholdMask c = pdsgen::threshold_mask(params(2, 40, 24, 1, 0, 10));
  CHECK(a.rank == b.rank);
  CHECK(a.rank != c.rank);
}

TEST_CASE("threshold masks give the same ranks on every machine (known hashes)") {
  // FNV-1a of the ranks, recorded on the development machine when the final swap pass (and the
  // 3D schedule) came in. Nothing that decides a rank may call libm, whose results
  // differ between CPUs: a machine where this fails makes other masks than the one that
  // recorded them. A deliberate change of the algorithm records new values here.
  auto fnv = [](const std::vector<std::uint32_t>& rank) {
    std::uint64_t h = 14695981039346656037ull;
    for (std::uint32_t r : rank) {
      for (int byte = 0; byte < 4; ++byte) h = (h ^ ((r >> (8 * byte)) & 0xff)) * 1099511628211ull;
    }
    return h;
  };
  CHECK(fnv(pdsgen::threshold_mask(params(2, 96, 64, 1, 0, 7)).rank) == 0x4f55b6fc04be9f99ull);
  CHECK(fnv(pdsgen::threshold_mask(params(2, 50, 70, 1, 6.5, 3)).rank) == 0x67a9419f2e9b7d61ull);
  CHECK(fnv(pdsgen::threshold_mask(params(3, 16, 12, 10, 0, 7)).rank) == 0x5bcf4ddaa99b2511ull);
}

TEST_CASE("threshold parameters are validated with the field named") {
  auto field_of = [](const ThresholdParams& p) {
    try {
      p.validate();
    } catch (const pdsgen::Error& e) {
      return e.field();
    }
    return std::string("ok");
  };
  CHECK(field_of(params(2, 0, 4, 1)) == "size[0]");
  CHECK(field_of(params(2, 4, 70000, 1)) == "size[1]");
  CHECK(field_of(params(2, 4, 4, 1, 1.0)) == "radius");
  CHECK(field_of(params(2, 4, 4, 1, NAN)) == "radius");
  CHECK(field_of(params(4, 4, 4, 1)) == "dimension");
  CHECK(field_of(params(3, 4, 4, 0)) == "size[2]");
  CHECK(field_of(params(3, 2048, 2048, 1024)) == "size");
  CHECK(field_of(params(2, 4, 4, 1, 1.01)) == "ok");
}

// Quality at 256^2, seeds 1 and 2, levels 0.1 0.25 0.5 0.75 0.9 (the targets: mean
// LF_half <= 0.12, no touching minority pixels at 0.1 and 0.9, seam equal to inside).
// Measured with this file's metrics over seeds 1-8 (see mask_threshold.cpp for the schedule),
// before the swap pass, which moves them by at most 0.002:
// per-level LF_half 0.055 0.074 0.127 0.084 0.078, mean 0.0835 with a seed-to-seed standard
// deviation of about 0.0006 for the mean and at most 0.0015 for one level. The bounds sit about
// five standard deviations above the means, so they hold for these fixed seeds but catch a
// regression of a few per cent; the target (0.12) is checked as well.
TEST_CASE("threshold masks meet the quality figures at 256^2 (regression bounds)") {
  const double level[] = {0.1, 0.25, 0.5, 0.75, 0.9};
  const double bound[] = {0.063, 0.082, 0.135, 0.092, 0.086};
  for (std::uint64_t seed : {1, 2}) {
    const pdsgen::ThresholdMask mask = pdsgen::threshold_mask(params(2, 256, 256, 1, 0, seed));
    double mean = 0;
    for (int l = 0; l < 5; ++l) {
      const std::vector<std::uint8_t> on = pdsgen::test::threshold_pattern(mask.rank, level[l]);
      const double lf = pdsgen::test::lf_half(on, 256);
      INFO("seed " << seed << " level " << level[l] << " LF_half " << lf);
      CHECK(lf < bound[l]);
      mean += lf / 5;
      const double adjacent = pdsgen::test::adjacent_fraction(on, 256, 256);
      if (level[l] == 0.1 || level[l] == 0.9) {
        CHECK(adjacent == 0.0);
      } else {
        // Touching pairs are common at these densities, so the seam statistic has counts to
        // compare: about 200-400 pairs per boundary line, a Poisson-like spread of 5-7 %, and
        // two seams averaged. 0.85-1.15 is over three standard deviations either way.
        const double seam = pdsgen::test::seam_ratio(on, 256, 256);
        INFO("seam " << seam);
        CHECK(seam > 0.85);
        CHECK(seam < 1.15);
      }
    }
    INFO("seed " << seed << " mean LF_half " << mean);
    CHECK(mean < 0.0875);
    CHECK(mean <= 0.12);
  }
}

// The dense side's minority at 0.9 touches nowhere, as the sparse side's at 0.1 (a Poisson-disk
// set), in every type a mask is written as: the pattern pdsanalyze --mask thresholds from 8- and
// 16-bit values ((v + 1/2) / 2^bits < f) and from float ones. Without the final repair some
// seeds leave a pair or two at 0.9. The levels above 0.9 hold subsets of its minority.
TEST_CASE(
    "no two minority pixels touch at 0.1 and 0.9 and above in 8- and 16-bit and float masks") {
  struct Case {
    int w, h;
    std::uint64_t seeds;
  };
  for (const Case c : {Case{64, 64, 12}, Case{128, 128, 8}, Case{256, 256, 4}, Case{96, 160, 8},
                       Case{61, 47, 8}}) {
    for (std::uint64_t seed = 1; seed <= c.seeds; ++seed) {
      const std::vector<std::uint32_t> rank =
          pdsgen::threshold_mask(params(2, c.w, c.h, 1, 0, seed)).rank;
      const std::size_t n = rank.size();
      // levels 0: the float value.
      for (const std::uint32_t levels : {256u, 65536u, 0u}) {
        for (const double f : {0.1, 0.9, 0.95, 0.99}) {
          std::vector<std::uint8_t> on(n);
          for (std::size_t i = 0; i < n; ++i) {
            const double value = levels == 0
                                     ? static_cast<float>(pdsgen::rank_value(rank[i], n))
                                     : (pdsgen::rank_level(rank[i], n, levels) + 0.5) / levels;
            on[i] = value < f;
          }
          INFO(c.w << "x" << c.h << " seed " << seed << " levels " << levels << " f " << f);
          CHECK(pdsgen::test::adjacent_fraction(on, c.w, c.h) == 0.0);
        }
      }
    }
  }
}

// The mask's values as one random number a pixel: the final swap pass takes the grey-value low
// band from about 0.00063 (the masks without it, seeds 1-4) to about 0.0002; seeds 1 and 2
// measure 0.00019-0.00021 here. 0.0003 is the goal it was made for.
TEST_CASE("threshold masks are blue as grey values (the low band of the ranks)") {
  for (std::uint64_t seed : {1, 2}) {
    const pdsgen::ThresholdMask mask = pdsgen::threshold_mask(params(2, 256, 256, 1, 0, seed));
    const double band = pdsgen::test::grey_low_band(mask.rank, 256);
    INFO("seed " << seed << " grey band " << band);
    CHECK(band < 0.0003);
  }
  // The same metric on a random permutation is about 1 (so a low figure is not the metric's).
  std::vector<std::uint32_t> rank(128 * 128);
  std::uint64_t state = 99;
  for (std::size_t i = 0; i < rank.size(); ++i) rank[i] = static_cast<std::uint32_t>(i);
  for (std::size_t i = rank.size(); i > 1; --i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    std::swap(rank[i - 1], rank[(state >> 33) % i]);
  }
  const double white = pdsgen::test::grey_low_band(rank, 128);
  CHECK(white > 0.7);
  CHECK(white < 1.3);
}

// The swap pass moves only ranks in [swap_low, swap_high) * N (and above the radius level):
// the sparsest and densest levels, the Poisson-disk ones among them, are the masks' without it.
TEST_CASE("the swap pass leaves the sparsest and densest levels as they were") {
  for (int dimension : {2, 3}) {
    ThresholdParams p = dimension == 2 ? params(2, 96, 80, 1, 0, 5) : params(3, 20, 18, 16, 0, 5);
    pdsgen::detail::MaskKernel kernel = pdsgen::detail::default_mask_kernel(dimension);
    const std::vector<std::uint32_t> swapped = pdsgen::detail::threshold_mask(p, kernel).rank;
    kernel.swap_passes = 0;
    const std::vector<std::uint32_t> plain = pdsgen::detail::threshold_mask(p, kernel).rank;
    const double n = static_cast<double>(plain.size());
    std::size_t moved = 0, kept_outside = 0, outside = 0;
    for (std::size_t i = 0; i < plain.size(); ++i) {
      const bool inside =
          plain[i] >= std::ceil(kernel.swap_low * n) && plain[i] < std::floor(kernel.swap_high * n);
      if (!inside) {
        ++outside;
        kept_outside += swapped[i] == plain[i];
      }
      moved += swapped[i] != plain[i];
    }
    INFO("dimension " << dimension << ": " << moved << " pixels moved");
    CHECK(kept_outside == outside);
    CHECK(moved > plain.size() / 100);  // the pass does something
  }
}

// Between the nested sparse sets (below radius_level) each shell is ranked by void-and-cluster,
// not in acceptance order (which made the levels inside a shell the coarser set plus a random
// part of the shell: LF_half 0.25-0.35 at these levels, measured before the change). Seeds 1-4
// give 0.086-0.117, seed-to-seed sd at most 0.004 per level; 0.135 is five of them above the
// worst level's mean (0.113 at f = 0.01).
TEST_CASE("the sparse levels between nested Poisson-disk sets are blue") {
  for (std::uint64_t seed : {1, 2, 3, 4}) {
    const pdsgen::ThresholdMask mask = pdsgen::threshold_mask(params(2, 256, 256, 1, 0, seed));
    for (double level : {0.01, 0.02, 0.03, 0.045, 0.06}) {
      REQUIRE(level * 65536 < static_cast<double>(mask.radius_level));
      const double lf =
          pdsgen::test::lf_half(pdsgen::test::threshold_pattern(mask.rank, level), 256);
      INFO("seed " << seed << " level " << level << " LF_half " << lf);
      CHECK(lf < 0.135);
    }
  }
}

TEST_CASE("the test metrics tell white noise from blue noise") {
  // A random permutation: LF_half about 1 (the periodogram of white noise), so the metric
  // itself is not what makes the masks pass. Over the ~800 frequencies below f_g / 2 at
  // f = 0.5 the mean of exponential-like terms has a standard deviation of about 0.035.
  std::vector<std::uint32_t> rank(256 * 256);
  std::uint64_t state = 12345;
  for (std::size_t i = 0; i < rank.size(); ++i) rank[i] = static_cast<std::uint32_t>(i);
  for (std::size_t i = rank.size(); i > 1; --i) {
    state = state * 6364136223846793005ULL + 1442695040888963407ULL;
    std::swap(rank[i - 1], rank[(state >> 33) % i]);
  }
  const double lf = pdsgen::test::lf_half(pdsgen::test::threshold_pattern(rank, 0.5), 256);
  CHECK(lf > 0.85);
  CHECK(lf < 1.15);
  CHECK(pdsgen::test::adjacent_fraction(pdsgen::test::threshold_pattern(rank, 0.1), 256, 256) >
        0.45);  // white noise: 1 - 0.9^8 = 0.57
}
