// estimated_peak_bytes() against the real heap peak of sample(), counted by the operator
// new/delete replacements of helpers/counting_new.cpp (linked into this executable only). The
// estimate is what the budget (SamplerParams::max_memory_bytes, pdsgen --max-memory) is checked
// against before anything is allocated, so it must bound the peak on every kind of box; and it must
// not be so loose that it refuses jobs that would fit: on boxes of 1e4 points or more it stays
// within 2x of the peak. The runs are deterministic (fixed seeds), so the peaks are exact,
// repeatable numbers, not samples.
#include <cmath>
#include <cstdlib>
#include <limits>

#include <catch2/catch.hpp>

#include "helpers/counting_new.h"
#include "helpers/error_matcher.h"

#include "pdsgen/describe_bytes.h"
#include "pdsgen/error.h"
#include "pdsgen/sampler.h"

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
