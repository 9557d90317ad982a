// The packed form of a 3D cover between visits (src/core/packed_cover.h): unpacking must give
// back the very cover that was packed (mask, tail in order, box count, and the measure by the
// engine's sums), with `seen` rounded down, through repacks that shrink and grow the block.
// Random masks mix empty, sparse and full quarters, so every flag pattern's paths are taken.
#include <pdsgen/rng.h>

#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>
#include <vector>

#include "packed_cover.h"

namespace {

struct NoBound {};
struct Bound {
  double r_lo = 0;
};

template <bool V>
struct TestSubCell : std::conditional_t<V, Bound, NoBound> {
  std::array<std::uint32_t, 3> lo;
  std::uint32_t level;
};

template <bool V>
struct TestCover {
  std::uint64_t mask[8] = {};
  std::vector<TestSubCell<V>> tail;
  double measure = 0;
  double seen = 0;
  std::uint32_t boxes = 0;
};

constexpr int kLevels = 33;

template <bool V>
TestCover<V> random_cover(pdsgen::SplitMix64& rng) {
  TestCover<V> cover;
  const std::uint64_t kind = rng.next() % 4;  // how full the quarters are
  for (std::uint64_t& word : cover.mask) {
    for (int q = 0; q < 4; ++q) {
      const std::uint64_t pick = rng.next();
      std::uint64_t part = 0;
      if (kind == 3 || pick % 4 < kind) part = (pick >> 8) & 0xffff;
      if (kind == 2 && pick % 16 == 0) part = 0xffff;
      word |= part << (16 * q);
    }
    cover.boxes += static_cast<std::uint32_t>(pdsgen::detail::BoxMask<3>::popcount(word));
  }
  const std::size_t tail = rng.next() % 4 == 0 ? 0 : rng.next() % 60;
  for (std::size_t k = 0; k < tail; ++k) {
    TestSubCell<V> s;
    s.level = static_cast<std::uint32_t>(4 + rng.next() % (kLevels - 4));
    // A corner at level l is a multiple of 2^(32 - l) (the level's side in fixed point).
    for (std::uint32_t& c : s.lo) {
      const auto bits = static_cast<std::uint32_t>(rng.next());
      c = s.level == 32 ? bits : bits >> (32 - s.level) << (32 - s.level);
    }
    if constexpr (V) s.r_lo = 0.5 + static_cast<double>(rng.next() % 1000) / 7;
    cover.tail.push_back(s);
  }
  cover.seen = static_cast<double>(rng.next() % 1000000) / 997.0 + 1e-3;
  return cover;
}

template <bool V>
void check_round_trip() {
  using Packed = pdsgen::detail::PackedCover<TestCover<V>, TestSubCell<V>, V>;
  std::array<double, kLevels> level_measure;
  for (int l = 0; l < kLevels; ++l) level_measure[l] = 1.0 / static_cast<double>(1ull << l) / 3;
  const double box_measure = level_measure[3];
  pdsgen::SplitMix64 rng(17 + V);
  Packed packed;
  TestCover<V> out;
  for (int trial = 0; trial < 3000; ++trial) {
    // The same slot repacked: sizes go up and down, and each pack overwrites the last.
    const TestCover<V> in = random_cover<V>(rng);
    packed.pack(in);
    packed.unpack(out, box_measure, level_measure.data());
    INFO("trial " << trial);
    for (int k = 0; k < 8; ++k) REQUIRE(out.mask[k] == in.mask[k]);
    REQUIRE(out.boxes == in.boxes);
    REQUIRE(out.tail.size() == in.tail.size());
    double measure = static_cast<int>(in.boxes) * box_measure;
    for (std::size_t k = 0; k < in.tail.size(); ++k) {
      REQUIRE(out.tail[k].lo == in.tail[k].lo);
      REQUIRE(out.tail[k].level == in.tail[k].level);
      if constexpr (V) REQUIRE(out.tail[k].r_lo == in.tail[k].r_lo);
      measure += level_measure[in.tail[k].level];
    }
    REQUIRE(out.measure == measure);  // the same sums in the same order: the same bits
    // Rounded down to a float: at most the time, and the largest float that is.
    const double seen = packed.seen();
    REQUIRE(seen <= in.seen);
    REQUIRE(static_cast<double>(std::nextafter(static_cast<float>(seen),
                                               std::numeric_limits<float>::infinity())) > in.seen);
    REQUIRE(out.seen == seen);
    if (trial % 7 == 0) packed.release();
  }
  packed.release();
}

}  // namespace

TEST_CASE("a packed 3D cover unpacks to the cover that was packed") {
  check_round_trip<false>();
  check_round_trip<true>();
}
