// estimated_peak_bytes() against the real heap peak of sample(), counted by the operator
// new/delete replacements of helpers/counting_new.cpp (linked into this executable only). The
// estimate is what the budget (SamplerParams::max_memory_bytes, pdsgen --max-memory) is checked
// against before anything is allocated, so it must bound the peak on every kind of box; and it must
// not be so loose that it refuses jobs that would fit: on boxes of 1e4 points or more it stays
// within 2x of the peak. The runs are deterministic (fixed seeds), so the peaks are exact,
// repeatable numbers, not samples.
#include <array>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <vector>

#include <catch2/catch.hpp>

#include "helpers/counting_new.h"
#include "helpers/error_matcher.h"

#include "pdsgen/describe_bytes.h"
#include "pdsgen/error.h"
#include "pdsgen/mask.h"
#include "pdsgen/sampler.h"
#include "sampler_model.h"

namespace {

using pdsgen::Boundary;
using pdsgen::SamplerParams;
using pdsgen::StopRule;

// The heap peak of one sample() call above what was live before it; the result is kept alive
// until the peak is read, as a caller would keep it.
double measured_peak(const SamplerParams& params) {
  const std::size_t before = pdsgen::test::heap_live();
  pdsgen::test::reset_heap_peak();
  const pdsgen::PointSet points = pdsgen::sample(params);
  REQUIRE(points.size() > 0);
  return static_cast<double>(pdsgen::test::heap_peak() - before);
}

SamplerParams box(int dimension, double side, double radius, Boundary boundary) {
  SamplerParams p;
  p.dimension = dimension;
  p.extent = {side, side * 0.75, side * 0.6};
  p.radius = radius;
  p.boundary = boundary;
  p.seed = 7;
  return p;
}

// On one thread and on four: every thread has its own buffers, and the covers held at once
// depend on the schedule, so the bound must hold for any of them.
void check(SamplerParams p, bool large) {
  for (const unsigned threads : {1u, 4u}) {
    p.threads = threads;
    const double peak = measured_peak(p);
    const double estimate = pdsgen::estimated_peak_bytes(p);
    INFO("dimension " << p.dimension << ", extent " << p.extent[0] << ", radius " << p.radius
                      << ", stop " << static_cast<int>(p.stop) << ", threads " << threads
                      << ": peak " << peak << " bytes, estimate " << estimate);
    CHECK(peak <= estimate);
    if (large) CHECK(estimate <= 2 * peak);
  }
}

}  // namespace

TEST_CASE("the memory estimate bounds the sampler's heap peak, 2D") {
  // Sides from just above 2R to 1000R; 1.37 makes cells larger than R (floor(extent / R)).
  for (const double side : {2.7, 5.0, 20.0, 100.0}) {
    for (const Boundary b : {Boundary::periodic, Boundary::bounded})
      check(box(2, side, 1, b), false);
  }
  check(box(2, 600, 1, Boundary::periodic), true);
  check(box(2, 600, 1.37, Boundary::bounded), true);
  for (const double tau : {0.05, 1.0, 5.0, 30.0}) {
    SamplerParams p = box(2, 600, 1, Boundary::periodic);
    p.stop = StopRule::time;
    p.time = tau;
    check(p, false);
  }
  // Counts stop at a time first: a small one far below the estimate (made for any count), one
  // at 0.85 of saturation (188 000 points here), which takes three sweeps, within 2x of it.
  for (const std::uint64_t count : {1000, 160000}) {
    SamplerParams p = box(2, 600, 1, Boundary::periodic);
    p.stop = StopRule::count;
    p.count = count;
    check(p, count > 1000);
  }
}

TEST_CASE("the memory estimate bounds the sampler's heap peak, 3D") {
  for (const double side : {3.6, 6.0, 15.0}) {
    for (const Boundary b : {Boundary::periodic, Boundary::bounded})
      check(box(3, side, 1, b), false);
  }
  check(box(3, 45, 1, Boundary::periodic), true);
  check(box(3, 45, 1.37, Boundary::bounded), true);
  for (const double tau : {0.05, 1.0, 5.0}) {
    SamplerParams p = box(3, 40, 1, Boundary::periodic);
    p.stop = StopRule::time;
    p.time = tau;
    check(p, false);
  }
  for (const std::uint64_t count : {500, 11000}) {
    SamplerParams p = box(3, 40, 1, Boundary::periodic);
    p.stop = StopRule::count;
    p.count = count;
    check(p, false);
  }
}

namespace {

// threshold_mask()'s heap peak above what was live before, the mask kept alive until it is read.
double measured_mask_peak(const pdsgen::ThresholdParams& params) {
  const std::size_t before = pdsgen::test::heap_live();
  pdsgen::test::reset_heap_peak();
  const pdsgen::ThresholdMask mask = pdsgen::threshold_mask(params);
  REQUIRE(mask.rank.size() == mask.grid.pixels());
  return static_cast<double>(pdsgen::test::heap_peak() - before);
}

void check_mask(int dimension, std::array<int, 3> size, double radius, bool tight,
                std::vector<int> thread_counts = {1, 2, 4, 7}) {
  pdsgen::ThresholdParams p;
  p.dimension = dimension;
  p.size = size;
  p.radius = radius;
  p.seed = 3;
  // 2D slabs of rows (one per thread, 64 rows or more each) hold per-slab buffers: 2, 4 and 7
  // threads leave 2, 4 and 7 slabs on 448 rows.
  for (const int threads : thread_counts) {
    p.threads = threads;
    const double peak = measured_mask_peak(p);
    const double estimate = pdsgen::estimated_peak_bytes(p);
    INFO("dimension " << dimension << ", size " << size[0] << "x" << size[1] << "x" << size[2]
                      << ", radius " << radius << ", threads " << threads << ": peak " << peak
                      << " bytes, estimate " << estimate);
    CHECK(peak <= estimate);
    if (tight) CHECK(estimate <= 1.5 * peak);
  }
}

}  // namespace

TEST_CASE("the memory estimate bounds the threshold mask's heap peak, 2D and 3D") {
  check_mask(2, {64, 64, 1}, 0, true);
  check_mask(2, {320, 448, 1}, 0, true);
  check_mask(3, {16, 16, 16}, 0, true);
  check_mask(3, {40, 32, 24}, 0, true);
  // Other radii: the bound on the lattice levels' pixels (a packing bound) is loose below R = 3.
  check_mask(2, {160, 192, 1}, 1.5, false, {1, 3});
  check_mask(2, {256, 128, 1}, 12, true, {1, 2});
  check_mask(3, {24, 24, 24}, 1.2, false, {1, 2});
  check_mask(3, {24, 24, 24}, 8, true, {1, 2});
}

namespace {

// The peak of a rasterizer above the live bytes, its image kept until the peak is read.
template <typename Rasterize>
double measured_raster_peak(const Rasterize& rasterize) {
  const std::size_t before = pdsgen::test::heap_live();
  pdsgen::test::reset_heap_peak();
  const std::vector<float> image = rasterize();
  REQUIRE(!image.empty());
  return static_cast<double>(pdsgen::test::heap_peak() - before);
}

}  // namespace

// The image outputs' estimate (pdsgen::io::output_peak_bytes) charges a rasterizer its image
// and kNearestIndexBytesPerPoint: the threads' own state is a few words, so the peak must not
// grow with their count.
TEST_CASE("the rasterizers' heap peak: the image, the nearest-point index, nothing per thread") {
  for (const int dimension : {2, 3}) {
    SamplerParams s;
    s.dimension = dimension;
    s.extent =
        dimension == 2 ? std::array<double, 3>{384, 256, 1} : std::array<double, 3>{48, 40, 32};
    s.radius = 3;
    const pdsgen::PointSet points = pdsgen::sample(s);
    const double pixels = s.extent[0] * s.extent[1] * s.extent[2];
    const double model = 4 * pixels + pdsgen::kNearestIndexBytesPerPoint * points.size();
    double first[3] = {0, 0, 0};
    for (const int threads : {1, 2, 4, 7}) {
      const double peaks[3] = {
          measured_raster_peak([&] { return pdsgen::rasterize_dots(points, {}, threads); }),
          measured_raster_peak([&] { return pdsgen::rasterize_distance(points, {}, threads); }),
          measured_raster_peak([&] { return pdsgen::rasterize_cells(points, 5, {}, threads); })};
      for (int kind = 0; kind < 3; ++kind) {
        INFO("dimension " << dimension << ", "
                          << (kind == 0   ? "dots"
                              : kind == 1 ? "distance"
                                          : "cells")
                          << ", threads " << threads << ": peak " << peaks[kind] << " bytes, model "
                          << model << ", one thread " << first[kind]);
        CHECK(peaks[kind] <= model);
        if (threads == 1) first[kind] = peaks[kind];
        CHECK(peaks[kind] <= first[kind] + 256.0 * threads);
      }
    }
  }
}

TEST_CASE("the budget refuses a box before allocating, with the figures in the message") {
  SamplerParams p = box(2, 600, 1, Boundary::periodic);
  const auto needed = static_cast<std::uint64_t>(std::ceil(pdsgen::estimated_peak_bytes(p)));
  p.max_memory_bytes = needed - 1;
  pdsgen::test::reset_heap_peak();
  const std::size_t before = pdsgen::test::heap_live();
  CHECK_THROWS_MATCHES((void)pdsgen::sample(p), pdsgen::Error,
                       pdsgen_test::ErrorIs(pdsgen::ErrorCode::resource_limit, {"max_memory_bytes"},
                                            "max_memory_bytes: sampling needs about 12 MiB, over "
                                            "the limit of 12 MiB"));
  // Only the exception's own strings were allocated.
  CHECK(pdsgen::test::heap_peak() - before < 4096);
  p.max_memory_bytes += 1;
  CHECK_NOTHROW(p.validate());
}

TEST_CASE("describe_bytes") {
  CHECK(pdsgen::describe_bytes(0) == "0 bytes");
  CHECK(pdsgen::describe_bytes(1023) == "1023 bytes");
  CHECK(pdsgen::describe_bytes(1536) == "1.5 KiB");
  CHECK(pdsgen::describe_bytes(8.0 * (1 << 30)) == "8.0 GiB");
  CHECK(pdsgen::describe_bytes(300.0 * (1 << 20)) == "300 MiB");
  CHECK(pdsgen::describe_bytes(2.5e19) == "22 EiB");
  CHECK(pdsgen::describe_bytes(1e25) == "1e+25 bytes");
  CHECK(pdsgen::describe_bytes(std::numeric_limits<double>::infinity()) == "more than 1e300 bytes");
  CHECK(pdsgen::describe_bytes(std::numeric_limits<double>::quiet_NaN()) ==
        "more than 1e300 bytes");
}

TEST_CASE("the memory estimate bounds the sampler's heap peak with a spacing map") {
  // Smooth periodic density maps from 1 to ratio^d (radius down to 1 / ratio), both rules; the
  // estimate counts the map's points and the buffers that grow with the ratio. From a ratio of 2
  // cells where r is small are cut into parts (detail::part_level), up to 8 per axis: in 3D at
  // ratio 16 (s cubed, so that r reaches 1 where s is least; a smaller box) 8 x 8 x 8, a word of
  // occupied parts per plane.
  for (const int dimension : {2, 3}) {
    for (const double ratio : {2.0, 4.0, 8.0, 16.0}) {
      if (dimension == 2 && ratio > 8) continue;
      if (dimension == 3 && ratio > 4 && ratio < 16) continue;
      for (const auto rule : {pdsgen::ConflictRule::max, pdsgen::ConflictRule::sum}) {
        auto map = std::make_shared<pdsgen::SpacingMap>();
        const std::size_t n = 8;
        map->size = {n, n, dimension == 3 ? n : 0};
        for (std::size_t k = 0; k < (dimension == 3 ? n * n * n : n * n); ++k) {
          const double u = (k % n + 0.5) / n, v = (k / n % n + 0.5) / n;
          const double s = (0.5 + 0.5 * std::cos(6.283185307179586 * u)) * (0.5 + 0.5 * v);
          const double w = ratio > 8 ? s * s * s : s;
          map->values.push_back(static_cast<float>(1 + (std::pow(ratio, dimension) - 1) * w));
        }
        SamplerParams p = box(dimension,
                              dimension == 2 ? 160
                              : ratio > 4    ? 4
                                             : 16,
                              1, Boundary::periodic);
        p.spacing = map;
        if (dimension == 3 && ratio > 4) REQUIRE(pdsgen::detail::max_part_level(p) == 3);
        p.conflict = rule;
        check(p, dimension == 2);
        p.boundary = Boundary::bounded;
        p.stop = StopRule::time;
        p.time = 1;
        check(p, false);
        // A count stops at a time first, as a time stop does, and then takes its earliest.
        SamplerParams counted = p;
        counted.stop = StopRule::saturation;
        counted.count = pdsgen::sample(counted).size() / 3;
        counted.stop = StopRule::count;
        check(counted, false);
      }
    }
  }
}
