// Sampling on several threads gives the same bytes as on one: every stop rule and boundary, 2D
// and 3D, boxes large enough that the workers meet at their slabs' edges, and boxes too small to
// share. Cancelling a threaded run stops every worker.
#include <pdsgen/error.h>
#include <pdsgen/sampler.h>

#include <catch2/catch.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "helpers/error_matcher.h"

using pdsgen::Boundary;
using pdsgen::ErrorCode;
using pdsgen::PointSet;
using pdsgen::SamplerParams;
using pdsgen::StopRule;
using pdsgen_test::ErrorIs;

namespace {

struct Case {
  std::string name;
  SamplerParams params;
};

SamplerParams make(int dimension, std::array<double, 3> extent, Boundary boundary,
                   std::uint64_t seed) {
  SamplerParams p;
  p.dimension = dimension;
  p.extent = extent;
  p.radius = 1;
  p.boundary = boundary;
  p.seed = seed;
  return p;
}

std::vector<Case> cases() {
  std::vector<Case> list;
  for (const Boundary boundary : {Boundary::periodic, Boundary::bounded}) {
    const std::string b = boundary == Boundary::periodic ? "periodic" : "bounded";
    list.push_back({"2D 160 x 120 " + b, make(2, {160, 120, 0}, boundary, 3)});
    // Slabs thick enough for private cells, which only their own worker touches, up to 4
    // threads (SAMPLER.md, "Threads").
    list.push_back({"2D 300 x 600 " + b, make(2, {300, 600, 0}, boundary, 11)});
    list.push_back({"3D 24 x 20 x 28 " + b, make(3, {24, 20, 28}, boundary, 4)});
    SamplerParams timed = make(2, {150, 90.5, 0}, boundary, 5);
    timed.stop = StopRule::time;
    timed.time = 1.5;
    list.push_back({"2D time 1.5 " + b, timed});
    SamplerParams counted = make(3, {20, 20, 30}, boundary, 6);
    counted.stop = StopRule::count;
    counted.count = 2000;
    list.push_back({"3D count 2000 " + b, counted});
    SamplerParams counted2 = make(2, {100, 100, 0}, boundary, 7);
    counted2.stop = StopRule::count;
    counted2.count = 5000;  // about 0.9 of saturation: the count's later sweeps
    list.push_back({"2D count 5000 " + b, counted2});
    // Slabs only a few cells thick, and fewer cells than threads.
    list.push_back({"2D 12 x 40 " + b, make(2, {40, 12, 0}, boundary, 8)});
    list.push_back({"2D 3 x 3 " + b, make(2, {3.5, 3.5, 0}, boundary, 9)});
    list.push_back({"3D 4 x 4 x 9 " + b, make(3, {4.5, 4.5, 9}, boundary, 10)});
  }
  return list;
}

bool same_bytes(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

}  // namespace

TEST_CASE("every thread count gives the same bytes", "[sampler][threads]") {
  for (const Case& c : cases()) {
    INFO(c.name);
    SamplerParams p = c.params;
    p.threads = 1;
    pdsgen::SampleStats serial_stats;
    const PointSet serial = pdsgen::sample(p, {&serial_stats});
    REQUIRE(serial.size() > 0);
    CHECK(serial_stats.threads == 1);
    for (unsigned threads : {2u, 3u, 4u, 7u}) {
      INFO(threads << " threads");
      p.threads = threads;
      pdsgen::SampleStats stats;
      const PointSet threaded = pdsgen::sample(p, {&stats});
      CHECK(stats.threads >= 1);
      CHECK(stats.threads <= threads);
      CHECK(same_bytes(threaded.positions, serial.positions));
      CHECK(same_bytes(threaded.times, serial.times));
      // The same work, whoever did it: every visit is a maximal run of one cell's proposals.
      CHECK(stats.darts == serial_stats.darts);
      CHECK(stats.visits == serial_stats.visits);
      // Walks that left their slab were deferred, and finished later.
      if (c.name.rfind("2D 300 x 600", 0) == 0 && threads <= 4) CHECK(stats.deferred > 0);
    }
  }
}

TEST_CASE("a box whose point blocks come in groups gives the same bytes on 2 threads",
          "[sampler][threads]") {
  // 1000 x 1000 at R = 1 bounds its points at 1.28 M (1 247 blocks of 1 024), more than 16
  // groups of 73 blocks (Sampler::point_group): the workers take their blocks from shared groups.
  SamplerParams p = make(2, {1000, 1000, 0}, Boundary::periodic, 12);
  p.threads = 1;
  const PointSet serial = pdsgen::sample(p);
  REQUIRE(serial.size() > 600000);
  p.threads = 2;
  const PointSet threaded = pdsgen::sample(p);
  CHECK(same_bytes(threaded.positions, serial.positions));
  CHECK(same_bytes(threaded.times, serial.times));
}

TEST_CASE("large boxes use the threads asked for, small ones fewer", "[sampler][threads]") {
  SamplerParams p = make(2, {160, 120, 0}, Boundary::periodic, 1);
  p.threads = 4;
  pdsgen::SampleStats stats;
  pdsgen::sample(p, {&stats});
  CHECK(stats.threads == 4);
  // Slabs of the slowest axis are at least 4 cells thick: 12 rows hold 3 slabs.
  p.extent = {40, 12, 0};
  pdsgen::sample(p, {&stats});
  CHECK(stats.threads == 3);
  // A periodic axis of fewer than 3 cells makes a cell its own neighbour: one thread.
  p.extent = {40, 2.5, 0};
  pdsgen::sample(p, {&stats});
  CHECK(stats.threads == 1);
  p.threads = 1025;
  CHECK_THROWS_AS(p.validate(), pdsgen::Error);
}

TEST_CASE("cancelling a threaded run stops every worker", "[sampler][threads][progress]") {
  SamplerParams p = make(3, {40, 40, 40}, Boundary::periodic, 2);
  p.threads = 4;
  std::atomic<int> calls{0};
  CHECK_THROWS_MATCHES(pdsgen::sample(p, {nullptr, [&](double) { return ++calls < 3; }}),
                       pdsgen::Error, ErrorIs(ErrorCode::cancelled));
  CHECK(calls == 3);
  // Progress is reported from the calling thread and reaches 1.
  std::vector<double> seen;
  pdsgen::sample(p, {nullptr, [&](double fraction) {
                       seen.push_back(fraction);
                       return true;
                     }});
  REQUIRE(seen.size() >= 3);
  CHECK(seen.back() == 1.0);
}
