// The 2D ball table of a cell's box mask (src/core/box_mask.h): stored as palette indices in
// rows that end at their last non-empty bin, it must give, for every ball centre, the very
// boxes of a plain table of one mask per bin (the sampler's covers, and so its output, depend
// on them bit for bit), and never a box that the ball does not contain.
#include <pdsgen/rng.h>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <tuple>
#include <type_traits>
#include <vector>

#include "box_mask.h"

namespace {

using Mask = pdsgen::detail::BoxMask<2>;

// A plain table: a mask per bin of R/64 over the quadrant of centres, each computed on its own
// with the table's arithmetic, and the lookup mirrored into the other quadrants.
class PlainTable {
 public:
  PlainTable(const std::array<double, 2>& side, double radius, double limit2) : limit2_(limit2) {
    width_ = radius / 64;
    for (int a = 0; a < 2; ++a) {
      for (int i = 0; i <= 8; ++i) edge_[a][i] = (i * (1.0 / 8)) * side[a];
      centre_[a] = 0.5 * side[a];
      bins_[a] = static_cast<int>(std::ceil((centre_[a] + radius) / width_));
    }
    table_.resize(static_cast<std::size_t>(bins_[0]) * bins_[1]);
    for (int by = 0; by < bins_[1]; ++by) {
      for (int bx = 0; bx < bins_[0]; ++bx) table_[index(bx, by)] = bin_mask(bx, by);
    }
  }

  std::uint64_t boxes(const double* x) const {
    const double dx = x[0] - centre_[0];
    const double dy = x[1] - centre_[1];
    const double bx = std::fabs(dx) / width_;
    const double by = std::fabs(dy) / width_;
    if (!(bx < bins_[0] && by < bins_[1])) return 0;
    std::uint64_t mask = table_[index(static_cast<int>(bx), static_cast<int>(by))];
    if (dx < 0) mask = mirror_rows(mask);
    if (dy < 0) mask = byte_swap(mask);
    return mask;
  }

 private:
  std::size_t index(int bx, int by) const {
    return static_cast<std::size_t>(by) * bins_[0] + static_cast<std::size_t>(bx);
  }
  std::uint64_t bin_mask(int bx, int by) const {
    const int bin[2] = {bx, by};
    double far[2][8];
    for (int a = 0; a < 2; ++a) {
      const double lo = centre_[a] + bin[a] * width_;
      const double hi = lo + width_;
      for (int i = 0; i < 8; ++i) {
        const double d = std::max(edge_[a][i + 1] - lo, hi - edge_[a][i]);
        far[a][i] = d * d;
      }
    }
    std::uint64_t inside = 0;
    for (int j = 0; j < 8; ++j) {
      for (int i = 0; i < 8; ++i) {
        inside |= std::uint64_t{far[0][i] + far[1][j] < limit2_} << (j * 8 + i);
      }
    }
    return inside;
  }
  static std::uint64_t mirror_rows(std::uint64_t mask) {
    std::uint64_t out = 0;
    for (int j = 0; j < 8; ++j) {
      for (int i = 0; i < 8; ++i) out |= (mask >> (j * 8 + i) & 1) << (j * 8 + 7 - i);
    }
    return out;
  }
  static std::uint64_t byte_swap(std::uint64_t mask) {
    std::uint64_t out = 0;
    for (int j = 0; j < 8; ++j) out |= (mask >> (j * 8) & 0xff) << ((7 - j) * 8);
    return out;
  }

  double limit2_;
  double width_ = 0;
  double edge_[2][9] = {};
  double centre_[2] = {};
  int bins_[2] = {};
  std::vector<std::uint64_t> table_;
};

// The boxes clear_ball() drops from a full mask.
std::uint64_t table_cleared(const Mask& mask, const double* x) {
  std::uint64_t m = ~std::uint64_t{0};
  mask.clear_ball(&m, x);
  return ~m;
}

// The boxes whose farthest corner the ball's own test puts inside.
std::uint64_t exact_cleared(const Mask& mask, const double* x, double limit2) {
  std::uint64_t m = ~std::uint64_t{0};
  mask.clear_within(&m, x, limit2);
  return ~m;
}

double uniform(pdsgen::SplitMix64& rng, double lo, double hi) {
  return lo + (hi - lo) * rng.uniform();
}

}  // namespace

TEST_CASE("box mask: the 2D ball table gives a plain table's boxes for every centre") {
  const double radius = 1;
  const double limit2 = radius * radius * (1 - 1e-12);
  // Cells as the grid makes them: sides from R to just under 2R, square or not, and narrower
  // than R where an axis holds one cell.
  const std::vector<std::array<double, 2>> sides = {{1, 1},         {1.0069, 1.0069}, {1.25, 1.5},
                                                    {1.999, 1.999}, {1.999, 1},       {0.4, 0.7}};
  pdsgen::SplitMix64 rng(29);
  for (const auto& side : sides) {
    INFO("side " << side[0] << " x " << side[1]);
    const Mask mask(side, radius, limit2);
    const PlainTable plain(side, radius, limit2);
    std::uint64_t cleared_any = 0;
    int partial = 0;
    const auto check = [&](double x0, double x1) {
      const double x[2] = {x0, x1};
      INFO("centre " << x0 << ", " << x1);
      const std::uint64_t cleared = table_cleared(mask, x);
      REQUIRE(cleared == plain.boxes(x));
      // Never a box that the ball does not contain.
      REQUIRE((cleared & ~exact_cleared(mask, x, limit2)) == 0);
      cleared_any |= cleared;
      partial += cleared != 0 && cleared != ~std::uint64_t{0};
    };
    // Random centres over every cell that a ball can reach into, and a little beyond.
    for (int n = 0; n < 200000; ++n) {
      check(uniform(rng, -radius - 0.1, side[0] + radius + 0.1),
            uniform(rng, -radius - 0.1, side[1] + radius + 0.1));
    }
    // Centres on the bins' edges along one axis, where the rounding of the bin decides.
    const double width = radius / 64;
    for (int k = -140; k <= 140; ++k) {
      const double on_edge[2] = {0.5 * side[0] + k * width, 0.5 * side[1] + k * width};
      for (int n = 0; n < 20; ++n) {
        check(on_edge[0], uniform(rng, -radius, side[1] + radius));
        check(uniform(rng, -radius, side[0] + radius), on_edge[1]);
      }
    }
    // Every box is dropped by some ball, and most balls drop some but not all.
    REQUIRE(cleared_any == ~std::uint64_t{0});
    REQUIRE(partial > 10000);
  }
}

// The 3D corner lattice (begin_corners, add_corners, corner_boxes) must name exactly the boxes of
// the mask whose 8 corners lie within the limit of some ball (each corner its own ball), with
// the lattice's arithmetic: the sampler's covers, and so its output, depend on them bit for bit.
TEST_CASE("box mask: the 3D corner lattice finds the boxes whose corners the balls cover") {
  using Mask3 = pdsgen::detail::BoxMask<3>;
  const double radius = 1;
  const double limit2 = radius * radius * (1 - 1e-12);
  const std::vector<std::array<double, 3>> sides = {
      {1, 1, 1}, {1.25, 1.5, 1.0069}, {1.999, 1, 1.5}, {0.4, 0.7, 1.2}};
  pdsgen::SplitMix64 rng(31);
  int found = 0, missed = 0;
  for (const auto& side : sides) {
    INFO("side " << side[0] << " x " << side[1] << " x " << side[2]);
    const Mask3 mask(side, radius, limit2);
    double edge[3][9];
    for (int a = 0; a < 3; ++a) {
      for (int i = 0; i <= 8; ++i) edge[a][i] = (i * (1.0 / 8)) * side[a];
    }
    for (int trial = 0; trial < 3000; ++trial) {
      // Masks from full to a few boxes, and 1 to 24 balls in and around the cell.
      std::uint64_t boxes[8];
      const double keep = uniform(rng, 0, 1) < 0.5 ? 0.02 : uniform(rng, 0, 1);
      for (std::uint64_t& word : boxes) {
        word = 0;
        for (int bit = 0; bit < 64; ++bit) word |= std::uint64_t{rng.uniform() < keep} << bit;
      }
      const int balls = 1 + static_cast<int>(rng.uniform() * 24);
      std::vector<std::array<double, 3>> centres(static_cast<std::size_t>(balls));
      for (auto& c : centres) {
        for (int a = 0; a < 3; ++a) c[a] = uniform(rng, -0.6 * radius, side[a] + 0.6 * radius);
      }
      Mask3::Corners corners;
      std::uint64_t any = 0;
      for (const std::uint64_t word : boxes) any |= word;
      REQUIRE(mask.begin_corners(boxes, corners) == (any != 0));
      if (any == 0) continue;
      for (const auto& c : centres) mask.add_corners(corners, c.data(), limit2);
      std::uint64_t covered[8];
      const bool some = Mask3::corner_boxes(corners, boxes, covered);
      const auto corner_covered = [&](int i, int j, int k) {
        for (const auto& c : centres) {
          const double dx = edge[0][i] - c[0], dy = edge[1][j] - c[1], dz = edge[2][k] - c[2];
          if (dx * dx < (limit2 - dz * dz) - dy * dy) return true;
        }
        return false;
      };
      std::uint64_t expected_any = 0;
      for (int z = 0; z < 8; ++z) {
        std::uint64_t expected = 0;
        for (int bit = 0; bit < 64; ++bit) {
          if (!(boxes[z] >> bit & 1)) continue;
          const int x = bit % 8, y = bit / 8;
          bool all = true;
          for (int corner = 0; corner < 8 && all; ++corner) {
            all = corner_covered(x + (corner & 1), y + (corner >> 1 & 1), z + (corner >> 2));
          }
          expected |= std::uint64_t{all} << bit;
          found += all;
          missed += !all;
        }
        INFO("trial " << trial << " plane " << z);
        REQUIRE(covered[z] == expected);
        expected_any |= expected;
      }
      REQUIRE(some == (expected_any != 0));
    }
  }
  // Both outcomes occur often.
  REQUIRE(found > 10000);
  REQUIRE(missed > 10000);
}

// The 2D corner lattice: the same, 9 x 9 points, one word of boxes.
TEST_CASE("box mask: the 2D corner lattice finds the boxes whose corners the balls cover") {
  const double radius = 1;
  const double limit2 = radius * radius * (1 - 1e-12);
  const std::vector<std::array<double, 2>> sides = {{1, 1}, {1.25, 1.5}, {1.999, 1}, {0.4, 0.7}};
  pdsgen::SplitMix64 rng(37);
  int found = 0, missed = 0;
  for (const auto& side : sides) {
    INFO("side " << side[0] << " x " << side[1]);
    const Mask mask(side, radius, limit2);
    double edge[2][9];
    for (int a = 0; a < 2; ++a) {
      for (int i = 0; i <= 8; ++i) edge[a][i] = (i * (1.0 / 8)) * side[a];
    }
    for (int trial = 0; trial < 20000; ++trial) {
      // Masks from full to a few boxes, and 1 to 12 balls in and around the cell.
      std::uint64_t boxes = 0;
      const double keep = uniform(rng, 0, 1) < 0.5 ? 0.1 : uniform(rng, 0, 1);
      for (int bit = 0; bit < 64; ++bit) boxes |= std::uint64_t{rng.uniform() < keep} << bit;
      const int balls = 1 + static_cast<int>(rng.uniform() * 12);
      std::vector<std::array<double, 2>> centres(static_cast<std::size_t>(balls));
      for (auto& c : centres) {
        for (int a = 0; a < 2; ++a) c[a] = uniform(rng, -0.6 * radius, side[a] + 0.6 * radius);
      }
      Mask::Corners corners;
      REQUIRE(mask.begin_corners(&boxes, corners) == (boxes != 0));
      if (boxes == 0) continue;
      for (const auto& c : centres) mask.add_corners(corners, c.data(), limit2);
      std::uint64_t covered = 0;
      const bool some = Mask::corner_boxes(corners, &boxes, &covered);
      const auto corner_covered = [&](int i, int j) {
        for (const auto& c : centres) {
          const double dx = edge[0][i] - c[0], dy = edge[1][j] - c[1];
          if (dx * dx < limit2 - dy * dy) return true;
        }
        return false;
      };
      std::uint64_t expected = 0;
      for (int bit = 0; bit < 64; ++bit) {
        if (!(boxes >> bit & 1)) continue;
        const int x = bit % 8, y = bit / 8;
        bool all = true;
        for (int corner = 0; corner < 4 && all; ++corner) {
          all = corner_covered(x + (corner & 1), y + (corner >> 1));
        }
        expected |= std::uint64_t{all} << bit;
        found += all;
        missed += !all;
      }
      INFO("trial " << trial);
      REQUIRE(covered == expected);
      REQUIRE(some == (expected != 0));
    }
  }
  // Both outcomes occur often.
  REQUIRE(found > 10000);
  REQUIRE(missed > 10000);
}

// select_bit() picks a dart's box: the k-th set bit of the mask, for every k below the count,
// must be the one a plain scan finds, and count() must count the mask's set bits (the output
// depends on both bit for bit). Masks of one word (2D) and eight (3D): random ones of every
// density, single bits, full and sparse words.
TEST_CASE("box mask: select_bit finds the k-th set bit, count() counts them") {
  const auto plain_select = [](const std::uint64_t* mask, int words, std::uint64_t k) {
    for (int i = 0; i < 64 * words; ++i) {
      if (mask[i / 64] >> (i % 64) & 1) {
        if (k == 0) return static_cast<std::uint32_t>(i);
        --k;
      }
    }
    return ~std::uint32_t{0};
  };
  pdsgen::SplitMix64 rng(41);
  const auto check = [&](const auto& mask) {
    constexpr int kWords = static_cast<int>(std::tuple_size_v<std::decay_t<decltype(mask)>>);
    using Boxes = pdsgen::detail::BoxMask<kWords == 1 ? 2 : 3>;
    std::uint64_t count = 0;
    for (int i = 0; i < 64 * kWords; ++i) count += mask[i / 64] >> (i % 64) & 1;
    REQUIRE(static_cast<std::uint64_t>(Boxes::count(mask.data())) == count);
    for (std::uint64_t k = 0; k < count; ++k) {
      INFO("k " << k << " of " << count << ", first word " << mask[0]);
      REQUIRE(Boxes::select_bit(mask.data(), k) == plain_select(mask.data(), kWords, k));
    }
  };
  for (int bit = 0; bit < 64; ++bit) check(std::array<std::uint64_t, 1>{std::uint64_t{1} << bit});
  check(std::array<std::uint64_t, 1>{~std::uint64_t{0}});
  for (int n = 0; n < 20000; ++n) {
    // Densities from sparse (an AND of several words) to dense (an OR).
    std::uint64_t word = rng.next();
    const int mix = n % 7;
    for (int i = 0; i < mix % 4; ++i) word &= rng.next();
    if (mix >= 4) word |= rng.next();
    if (word != 0) check(std::array<std::uint64_t, 1>{word});
  }
  for (int n = 0; n < 2000; ++n) {
    std::array<std::uint64_t, 8> mask{};
    for (std::uint64_t& word : mask) {
      const std::uint64_t r = rng.next();
      word = r % 3 == 0 ? 0 : rng.next() & rng.next();
    }
    mask[rng.next() % 8] |= std::uint64_t{1} << (rng.next() % 64);
    check(mask);
  }
}
