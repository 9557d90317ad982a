// Property tests of pdsgen::sample() on small cases, against the public API only: minimum
// distance (checked with an independent formula), points inside the box, stop rules that agree
// with each other, determinism, and one error per kind of invalid parameter.
// The statistical tests (law of the output) are in test_sampler_statistics.cpp, maximality in
// helpers/check_maximal.py.
#include <pdsgen/error.h>
#include <pdsgen/sampler.h>

#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

#include "helpers/error_matcher.h"
#include "helpers/reference.h"

using pdsgen::Boundary;
using pdsgen::ErrorCode;
using pdsgen::PointSet;
using pdsgen::SamplerParams;
using pdsgen::StopRule;
using pdsgen_test::ErrorIs;
using pdsgen_test::reference_distance2;
using pdsgen_test::thrown_field;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

SamplerParams make_params(int dimension, std::array<double, 3> extent, double radius,
                          Boundary boundary, std::uint64_t seed) {
  SamplerParams p;
  p.dimension = dimension;
  p.extent = extent;
  p.radius = radius;
  p.boundary = boundary;
  p.seed = seed;
  return p;
}

// Every coordinate in [0, extent), every time finite and >= 0, sizes consistent.
void check_well_formed(const PointSet& set, const SamplerParams& p) {
  REQUIRE(set.dimension == p.dimension);
  REQUIRE(set.positions.size() == set.size() * static_cast<std::size_t>(p.dimension));
  bool inside = true;
  bool times_ok = true;
  for (std::size_t i = 0; i < set.size(); ++i) {
    for (int a = 0; a < p.dimension; ++a) {
      const double x = set.point(i)[a];
      inside = inside && x >= 0.0 && x < p.extent[a];
    }
    times_ok = times_ok && std::isfinite(set.times[i]) && set.times[i] >= 0;
  }
  CHECK(inside);
  CHECK(times_ok);
}

// What the all-pairs pass saw, to prove that the wrap-around was exercised.
struct PairReport {
  long double min_distance2 = std::numeric_limits<long double>::infinity();
  std::array<bool, 3> wrapped_axis{false, false, false};  // a close pair whose image wraps axis a
  bool wrapped_corner = false;                            // ... wraps every axis at once
  std::array<bool, 6> near_face{};                        // a point within R/2 of each face
};

PairReport all_pairs(const PointSet& set, const SamplerParams& p) {
  PairReport report;
  const bool periodic = p.boundary == Boundary::periodic;
  const int d = p.dimension;
  const long double close2 = 4.0L * p.radius * p.radius;  // neighbours: closer than 2R
  for (std::size_t i = 0; i < set.size(); ++i) {
    for (int a = 0; a < d; ++a) {
      if (set.point(i)[a] < p.radius / 2) report.near_face[2 * a] = true;
      if (set.point(i)[a] > p.extent[a] - p.radius / 2) report.near_face[2 * a + 1] = true;
    }
    for (std::size_t j = i + 1; j < set.size(); ++j) {
      const long double d2 = reference_distance2(d, p.extent, periodic, set.point(i), set.point(j));
      report.min_distance2 = std::min(report.min_distance2, d2);
      if (!periodic || d2 >= close2) continue;
      bool all = true;
      for (int a = 0; a < d; ++a) {
        // The minimum image crosses the seam of axis a when the plain difference exceeds L/2.
        const bool wraps = std::fabs(set.point(i)[a] - set.point(j)[a]) > p.extent[a] / 2;
        report.wrapped_axis[a] = report.wrapped_axis[a] || wraps;
        all = all && wraps;
      }
      report.wrapped_corner = report.wrapped_corner || all;
    }
  }
  return report;
}

// Points sorted by (time, coordinates), for comparing sets that were listed in other orders.
std::vector<std::vector<double>> by_time(const PointSet& set) {
  std::vector<std::vector<double>> rows;
  for (std::size_t i = 0; i < set.size(); ++i) {
    std::vector<double> row{set.times[i]};
    row.insert(row.end(), set.point(i), set.point(i) + set.dimension);
    rows.push_back(row);
  }
  std::sort(rows.begin(), rows.end());
  return rows;
}

// Same length and the same bytes: stricter than ==, which would equate -0.0 with 0.0.
bool bitwise_equal(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

PointSet keep_until(const PointSet& set, double tau) {
  PointSet out = set;
  out.positions.clear();
  out.times.clear();
  for (std::size_t i = 0; i < set.size(); ++i) {
    if (set.times[i] > tau) continue;
    out.times.push_back(set.times[i]);
    out.positions.insert(out.positions.end(), set.point(i), set.point(i) + set.dimension);
  }
  return out;
}

struct BoxCase {
  const char* name;
  int dimension;
  std::array<double, 3> extent;
  double radius;
  Boundary boundary;
  bool expect_wrap;  // large enough that neighbours across every seam and corner must occur
};

const std::vector<BoxCase>& box_cases() {
  static const std::vector<BoxCase> cases{
      {"2D square 12x12", 2, {12, 12, 0}, 1, Boundary::periodic, true},
      {"2D 40x17.5", 2, {40, 17.5, 0}, 1, Boundary::periodic, true},
      {"2D 97.5x61.25 R=4", 2, {97.5, 61.25, 0}, 4, Boundary::periodic, true},
      // Just over 2R: the wrapped neighbour window holds the same cells twice.
      {"2D 2.05x3.3 (near the 2R limit)", 2, {2.05, 3.3, 0}, 1, Boundary::periodic, false},
      {"2D 5x2.01", 2, {5, 2.01, 0}, 1, Boundary::periodic, false},
      {"3D cube 6x6x6", 3, {6, 6, 6}, 1, Boundary::periodic, true},
      {"3D 12x9x7.25", 3, {12, 9, 7.25}, 1, Boundary::periodic, true},
      {"3D 2.1x2.5x3.2 (near the 2R limit)", 3, {2.1, 2.5, 3.2}, 1, Boundary::periodic, false},
      {"2D bounded 40x17.5", 2, {40, 17.5, 0}, 1, Boundary::bounded, false},
      {"2D bounded 1.5x0.7 (smaller than R)", 2, {1.5, 0.7, 0}, 1, Boundary::bounded, false},
      {"3D bounded 12x9x7.25", 3, {12, 9, 7.25}, 1, Boundary::bounded, false},
      {"3D bounded 1x1x1", 3, {1, 1, 1}, 1, Boundary::bounded, false},
  };
  return cases;
}

}  // namespace

TEST_CASE("all pairs are at least R apart (torus or plain distance)", "[sampler][distance]") {
  for (const BoxCase& box : box_cases()) {
    for (StopRule stop : {StopRule::saturation, StopRule::time}) {
      PairReport seen;
      for (std::uint64_t seed = 1; seed <= 8; ++seed) {
        SamplerParams p = make_params(box.dimension, box.extent, box.radius, box.boundary, seed);
        p.stop = stop;
        p.time = 2.0;
        INFO(box.name << ", seed " << seed << (stop == StopRule::time ? ", tau = 2" : ""));
        const PointSet set = pdsgen::sample(p);
        check_well_formed(set, p);
        REQUIRE(set.size() >= 1);
        const PairReport r = all_pairs(set, p);
        CHECK(r.min_distance2 >= static_cast<long double>(p.radius) * p.radius);
        seen.wrapped_corner = seen.wrapped_corner || r.wrapped_corner;
        for (int a = 0; a < 3; ++a)
          seen.wrapped_axis[a] = seen.wrapped_axis[a] || r.wrapped_axis[a];
        for (int f = 0; f < 6; ++f) seen.near_face[f] = seen.near_face[f] || r.near_face[f];
      }
      if (!box.expect_wrap || stop != StopRule::saturation) continue;
      // The distance check above only means something across the seams if pairs straddling
      // them occurred: require points near every face, close pairs across every seam, and a
      // close pair across a corner (wrapping all axes at once).
      INFO(box.name);
      for (int a = 0; a < box.dimension; ++a) {
        INFO("axis " << a);
        CHECK(seen.near_face[2 * a]);
        CHECK(seen.near_face[2 * a + 1]);
        CHECK(seen.wrapped_axis[a]);
      }
      CHECK(seen.wrapped_corner);
    }
  }
}

TEST_CASE("saturated sets are well formed on many seeds", "[sampler]") {
  // Cheap checks on more seeds than the all-pairs test affords: inside the box, finite times,
  // and nearest neighbours >= R via a brute-force pass over a modest box.
  for (int dimension : {2, 3}) {
    for (std::uint64_t seed = 100; seed < 140; ++seed) {
      const std::array<double, 3> extent{7.5, 6.25, 5.5};
      SamplerParams p = make_params(dimension, extent, 1, Boundary::periodic, seed);
      INFO("dimension " << dimension << ", seed " << seed);
      const PointSet set = pdsgen::sample(p);
      check_well_formed(set, p);
      CHECK(all_pairs(set, p).min_distance2 >= 1.0L);
    }
  }
}

TEST_CASE("same seed gives bit-identical output, other seeds other sets",
          "[sampler][determinism]") {
  const std::vector<SamplerParams> configs = [] {
    std::vector<SamplerParams> list;
    list.push_back(make_params(2, {40, 17.5, 0}, 1, Boundary::periodic, 5));
    list.push_back(make_params(3, {12, 9, 7.25}, 1, Boundary::periodic, 5));
    list.push_back(make_params(2, {40, 17.5, 0}, 1, Boundary::bounded, 5));
    SamplerParams timed = make_params(2, {64, 64, 0}, 1, Boundary::periodic, 5);
    timed.stop = StopRule::time;
    timed.time = 0.7;
    list.push_back(timed);
    SamplerParams counted = make_params(3, {10, 10, 10}, 1, Boundary::periodic, 5);
    counted.stop = StopRule::count;
    counted.count = 200;
    list.push_back(counted);
    return list;
  }();
  for (std::size_t c = 0; c < configs.size(); ++c) {
    INFO("config " << c);
    SamplerParams p = configs[c];
    const PointSet first = pdsgen::sample(p);
    const PointSet second = pdsgen::sample(p);
    CHECK(bitwise_equal(first.positions, second.positions));
    CHECK(bitwise_equal(first.times, second.times));
    for (std::uint64_t other : {6ULL, 7ULL, 0ULL, ~0ULL}) {
      p.seed = other;
      const PointSet different = pdsgen::sample(p);
      INFO("seed " << other);
      CHECK(different.positions != first.positions);
    }
  }
}

TEST_CASE("time-stopped sets are the saturated set's points with time <= tau", "[sampler][stop]") {
  for (const BoxCase& box : box_cases()) {
    for (std::uint64_t seed : {3ULL, 11ULL}) {
      INFO(box.name << ", seed " << seed);
      SamplerParams p = make_params(box.dimension, box.extent, box.radius, box.boundary, seed);
      const PointSet saturated = pdsgen::sample(p);
      for (double tau : {0.0, 0.1, 1.0, 10.0, 1e3}) {
        INFO("tau = " << tau);
        p.stop = StopRule::time;
        p.time = tau;
        const PointSet stopped = pdsgen::sample(p);
        check_well_formed(stopped, p);
        CHECK(by_time(stopped) == by_time(keep_until(saturated, tau)));
        for (double t : stopped.times) REQUIRE(t <= tau);
      }
    }
  }
}

TEST_CASE("count mode gives exactly N points: the first N in time", "[sampler][stop]") {
  for (const BoxCase& box : box_cases()) {
    for (std::uint64_t seed : {4ULL, 12ULL}) {
      INFO(box.name << ", seed " << seed);
      SamplerParams p = make_params(box.dimension, box.extent, box.radius, box.boundary, seed);
      const PointSet saturated = pdsgen::sample(p);
      const std::vector<std::vector<double>> order = by_time(saturated);
      const std::uint64_t total = saturated.size();
      for (std::uint64_t n : {std::uint64_t{1}, total / 3 + 1, total - 1, total}) {
        if (n == 0) continue;
        INFO("count = " << n << " of " << total);
        p.stop = StopRule::count;
        p.count = n;
        const PointSet counted = pdsgen::sample(p);
        check_well_formed(counted, p);
        REQUIRE(counted.size() == n);
        const std::vector<std::vector<double>> expected(order.begin(),
                                                        order.begin() + static_cast<long>(n));
        CHECK(by_time(counted) == expected);
        // The same state as stopping at the N-th arrival time.
        p.stop = StopRule::time;
        p.time = expected.back()[0];
        CHECK(by_time(pdsgen::sample(p)) == expected);
      }
      // One more than saturation holds: a valid request that cannot be met.
      p.stop = StopRule::count;
      p.count = total + 1;
      CHECK_THROWS_MATCHES(pdsgen::sample(p), pdsgen::Error,
                           ErrorIs(ErrorCode::unsatisfiable, {"count"}));
    }
  }
}

namespace {

// Runs validate() and sample() and checks that both report the expected code and field.
void expect_error(const SamplerParams& p, ErrorCode code, const std::string& field) {
  for (int via_sample = 0; via_sample < 2; ++via_sample) {
    INFO((via_sample ? "sample()" : "validate()"));
    const auto run = [&] {
      if (via_sample) {
        pdsgen::sample(p);
      } else {
        p.validate();
      }
    };
    CHECK_THROWS_MATCHES(run(), pdsgen::Error, ErrorIs(code, {field}));
  }
}

}  // namespace

TEST_CASE("each invalid parameter gives a pdsgen::Error naming it", "[sampler][errors]") {
  const SamplerParams base = make_params(2, {40, 17.5, 9}, 1, Boundary::periodic, 1);
  REQUIRE_NOTHROW(base.validate());

  SECTION("dimension") {
    for (int d : {4, 1, 0, -2}) {
      SamplerParams p = base;
      p.dimension = d;
      INFO("dimension " << d);
      expect_error(p, ErrorCode::invalid_argument, "dimension");
    }
  }
  SECTION("radius: NaN, <= 0, infinite") {
    for (double r : {kNaN, 0.0, -0.0, -1.0, kInf, -kInf}) {
      SamplerParams p = base;
      p.radius = r;
      INFO("radius " << r);
      expect_error(p, ErrorCode::invalid_argument, "radius");
    }
  }
  SECTION("extent: NaN, <= 0, infinite, on every used axis, both boundaries") {
    for (int dimension : {2, 3}) {
      for (Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
        for (int axis = 0; axis < dimension; ++axis) {
          for (double x : {kNaN, 0.0, -3.0, kInf}) {
            SamplerParams p = base;
            p.dimension = dimension;
            p.boundary = boundary;
            p.extent[axis] = x;
            INFO("dimension " << dimension << ", axis " << axis << " = " << x);
            expect_error(p, ErrorCode::invalid_argument, "extent[" + std::to_string(axis) + "]");
          }
        }
      }
    }
  }
  SECTION("periodic extent <= 2R") {
    for (int dimension : {2, 3}) {
      for (int axis = 0; axis < dimension; ++axis) {
        for (double x : {2.0, 1.999, 0.5}) {
          SamplerParams p = base;
          p.dimension = dimension;
          p.extent[axis] = x;
          INFO("dimension " << dimension << ", axis " << axis << " = " << x);
          expect_error(p, ErrorCode::invalid_argument, "extent[" + std::to_string(axis) + "]");
          // The same box is fine when bounded, and just over 2R is fine when periodic.
          p.boundary = Boundary::bounded;
          CHECK_NOTHROW(pdsgen::sample(p));
          p.boundary = Boundary::periodic;
          p.extent[axis] = std::nextafter(2.0, 3.0);
          CHECK_NOTHROW(pdsgen::sample(p));
        }
      }
    }
  }
  SECTION("unused extents are ignored") {
    SamplerParams p = base;
    p.extent[2] = kNaN;
    CHECK_NOTHROW(pdsgen::sample(p));
  }
  SECTION("count 0") {
    SamplerParams p = base;
    p.stop = StopRule::count;
    p.count = 0;
    expect_error(p, ErrorCode::invalid_argument, "count");
  }
  SECTION("time: negative, NaN, infinite") {
    for (double t : {-1.0, -1e-300, kNaN, kInf, -kInf}) {
      SamplerParams p = base;
      p.stop = StopRule::time;
      p.time = t;
      INFO("time " << t);
      expect_error(p, ErrorCode::invalid_argument, "time");
    }
    // Only read with StopRule::time.
    SamplerParams p = base;
    p.time = kNaN;
    CHECK_NOTHROW(pdsgen::sample(p));
  }
  SECTION("memory over the budget") {
    // 30000 x 30000 at R = 1 holds ~6e8 points at saturation: the output alone (24 bytes a
    // point) is ~15 GiB, over the default budget of 8 GiB whatever the grid costs.
    SamplerParams p = base;
    p.extent = {30000, 30000, 0};
    // The field must name a SamplerParams member the caller can change.
    const std::vector<std::string> members{"radius", "extent", "extent[0]", "extent[1]",
                                           "max_memory_bytes"};
    CHECK_THROWS_MATCHES(p.validate(), pdsgen::Error, ErrorIs(ErrorCode::resource_limit, members));
    const std::string field = thrown_field([&] { p.validate(); });
    // A small budget refuses a modest box (2000 x 2000: ~2.8e6 points, > 60 MiB of output).
    p.extent = {2000, 2000, 0};
    p.max_memory_bytes = std::uint64_t{16} << 20;
    expect_error(p, ErrorCode::resource_limit, field);
    // A box whose cell count overflows the grid's index, at any budget.
    p.extent = {1e6, 1e6, 0};
    p.max_memory_bytes = ~std::uint64_t{0};
    CHECK_THROWS_MATCHES(p.validate(), pdsgen::Error, ErrorIs(ErrorCode::resource_limit, members));
    // A denormal radius makes the same overflow.
    p = base;
    p.boundary = Boundary::bounded;
    p.radius = 1e-300;
    CHECK_THROWS_MATCHES(p.validate(), pdsgen::Error, ErrorIs(ErrorCode::resource_limit));
  }
  SECTION("count above what the box can hold") {
    SamplerParams p = base;
    p.stop = StopRule::count;
    p.count = 1000000000000ULL;
    expect_error(p, ErrorCode::unsatisfiable, "count");
  }
}

TEST_CASE("the progress callback reports the sweep and can cancel it", "[sampler][progress]") {
  const SamplerParams p = make_params(2, {200, 150, 0}, 1, Boundary::periodic, 9);
  std::vector<double> seen;
  const PointSet set = pdsgen::sample(p, {nullptr, [&](double fraction) {
                                            seen.push_back(fraction);
                                            return true;
                                          }});
  // 200 x 150 cells at R = 1: more than the reporting interval, so several calls.
  REQUIRE(seen.size() >= 3);
  CHECK(seen.front() == 0.0);
  CHECK(seen.back() == 1.0);
  CHECK(std::is_sorted(seen.begin(), seen.end()));
  // Observing does not change the result.
  const PointSet plain = pdsgen::sample(p);
  CHECK(set.positions == plain.positions);

  // Cancelling on the second call ends the run with ErrorCode::cancelled.
  int calls = 0;
  CHECK_THROWS_MATCHES(pdsgen::sample(p, {nullptr, [&](double) { return ++calls < 2; }}),
                       pdsgen::Error, ErrorIs(ErrorCode::cancelled));
  CHECK(calls == 2);
}

TEST_CASE("progress comes every 1024 visits, also while the first cells' resolution spreads",
          "[sampler][progress]") {
  // In 3D the resolution of the first cells reaches most of the grid before a second cell is
  // swept: seconds of work on large boxes, which a per-cell report would not interrupt. Every
  // 1024 visits (and every 4096 cells, initialising and sweeping) there is a report, so the
  // count of calls bounds the work between two of them whatever the box.
  // One thread: with several, the first worker reports on its own visits and, once its slab is
  // done, every few milliseconds until the others finish (test_sampler_threads.cpp).
  SamplerParams p = make_params(3, {30, 30, 30}, 1, Boundary::periodic, 3);
  p.threads = 1;
  pdsgen::SampleStats stats;
  std::uint64_t calls = 0;
  pdsgen::sample(p, {&stats, [&](double) {
                       ++calls;
                       return true;
                     }});
  INFO(calls << " calls, " << stats.visits << " visits, " << stats.cells << " cells");
  CHECK(calls >= stats.visits / 1024 + 2 * (stats.cells / 4096));
}
