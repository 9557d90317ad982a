// Threads in the core: the rasterizers and threshold masks give the same result for every
// thread count, bad counts are refused, a cancellation stops the threads, and parallel_for()
// keeps its fixed parts, rethrows the lowest failing part's error and carries on with fewer
// threads when one cannot start. Its own executable, core only, so that .ci/run can build and
// run it under ThreadSanitizer in a minute.
#include <atomic>
#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "helpers/error_matcher.h"
#include "parallel.h"
#include "pdsgen/error.h"
#include "pdsgen/mask.h"
#include "pdsgen/mask_kernel.h"

using pdsgen_test::ErrorIs;

namespace {

const std::vector<int> kThreadCounts{1, 2, 3, 4, 7};

pdsgen::PointSet small_set(int dimension) {
  pdsgen::SamplerParams params;
  params.dimension = dimension;
  params.extent = {23, 5, 3};
  params.radius = 1.1;
  params.seed = 7;
  return pdsgen::sample(params);
}

}  // namespace

TEST_CASE("the library gives the same images and masks for every thread count", "[threads]") {
  for (const int dimension : {2, 3}) {
    const pdsgen::PointSet points = small_set(dimension);
    const std::vector<float> distance = pdsgen::rasterize_distance(points);
    const std::vector<float> cells = pdsgen::rasterize_cells(points, 5);
    const std::vector<float> dots = pdsgen::rasterize_dots(points);
    pdsgen::ThresholdParams params;
    params.dimension = dimension;
    params.size = {23, 5, 3};
    const std::vector<std::uint32_t> rank = pdsgen::threshold_mask(params).rank;
    for (const int threads : kThreadCounts) {
      INFO(dimension << "D, " << threads << " threads");
      CHECK(pdsgen::rasterize_distance(points, {}, threads) == distance);
      CHECK(pdsgen::rasterize_cells(points, 5, {}, threads) == cells);
      CHECK(pdsgen::rasterize_dots(points, {}, threads) == dots);
      params.threads = threads;
      CHECK(pdsgen::threshold_mask(params).rank == rank);
    }
  }
}

TEST_CASE("dots: every thread count sets the same pixels, 2D and 3D", "[threads]") {
  // Many rows per thread, and points on the last pixel of each axis (clamped into the image).
  for (const int dimension : {2, 3}) {
    pdsgen::SamplerParams params;
    params.dimension = dimension;
    params.extent = {61, 47, 9};
    params.radius = 1.3;
    params.seed = 3;
    pdsgen::PointSet points = pdsgen::sample(params);
    for (int axis = 0; axis < dimension; ++axis)
      points.positions[axis] = params.extent[axis] - 1e-9;
    const std::vector<float> dots = pdsgen::rasterize_dots(points);
    std::size_t set = 0;
    for (float v : dots) set += v == 1.0f;
    CHECK(set > points.size() / 2);
    for (const int threads : kThreadCounts) {
      INFO(dimension << "D, " << threads << " threads");
      CHECK(pdsgen::rasterize_dots(points, {}, threads) == dots);
    }
  }
}

TEST_CASE("a threshold mask tall enough for slabs ranks as one thread does", "[threads]") {
  // 203 rows: 3 slabs of rows at most, the last one shorter; stages end inside rounds.
  pdsgen::ThresholdParams params;
  params.size = {150, 203, 1};
  params.seed = 11;
  const std::vector<std::uint32_t> rank = pdsgen::threshold_mask(params).rank;
  for (const int threads : {2, 3, 4, 7}) {
    INFO(threads << " threads");
    params.threads = threads;
    CHECK(pdsgen::threshold_mask(params).rank == rank);
  }
  // A custom schedule whose stages end at odd fractions.
  pdsgen::detail::MaskKernel kernel;
  kernel.stages = {{0.31, 1.4, 4.2}, {0.77, 1.1, 3.3}, {1.0, 1.6, 5.0}};
  kernel.swap_passes = 1;
  params.threads = 1;
  const std::vector<std::uint32_t> custom = pdsgen::detail::threshold_mask(params, kernel).rank;
  params.threads = 3;
  CHECK(pdsgen::detail::threshold_mask(params, kernel).rank == custom);
}

TEST_CASE("a 3D threshold mask's swap pass shares its bands of slices as one thread does",
          "[threads]") {
  // 64 slices: four bands of 16 for the swap pass (each at least 15 slices), two per parity.
  pdsgen::ThresholdParams params;
  params.dimension = 3;
  params.size = {16, 12, 64};
  params.seed = 4;
  const std::vector<std::uint32_t> rank = pdsgen::threshold_mask(params).rank;
  for (const int threads : {2, 3, 4}) {
    INFO(threads << " threads");
    params.threads = threads;
    CHECK(pdsgen::threshold_mask(params).rank == rank);
  }
}

TEST_CASE("rasterizing a cluster (the shared k-d tree) gives the same image on every count",
          "[threads]") {
  // Every point in one corner: the bucket grid gives up and the tree, built once by whichever
  // thread needs it first, answers for all.
  pdsgen::PointSet points;
  points.extent = {96, 40, 0};
  for (int i = 0; i < 400; ++i) {
    points.positions.insert(points.positions.end(), {0.01 * (i % 20), 0.01 * (i / 20)});
    points.times.push_back(i);
  }
  const std::vector<float> distance = pdsgen::rasterize_distance(points);
  for (const int threads : kThreadCounts) {
    INFO(threads << " threads");
    CHECK(pdsgen::rasterize_distance(points, {}, threads) == distance);
    CHECK(pdsgen::rasterize_cells(points, 3, {}, threads) == pdsgen::rasterize_cells(points, 3));
    CHECK(pdsgen::rasterize_dots(points, {}, threads) == pdsgen::rasterize_dots(points));
  }
}

TEST_CASE("thread counts outside 1 to kMaxThreads are refused, naming the field", "[threads]") {
  const pdsgen::PointSet points = small_set(2);
  for (const int threads : {0, -1, pdsgen::kMaxThreads + 1}) {
    INFO(threads);
    CHECK_THROWS_MATCHES(pdsgen::rasterize_distance(points, {}, threads), pdsgen::Error,
                         ErrorIs(pdsgen::ErrorCode::invalid_argument, {"threads"},
                                 "threads: must be 1 to 1024, got " + std::to_string(threads)));
    pdsgen::ThresholdParams mask;
    mask.threads = threads;
    CHECK_THROWS_AS(mask.validate(), pdsgen::Error);
    pdsgen::SamplerParams sampler;
    sampler.threads = threads;
    CHECK_THROWS_AS(sampler.validate(), pdsgen::Error);
  }
  CHECK(pdsgen::hardware_threads() >= 1);
}

TEST_CASE("a cancellation while threads run stops them and throws from the call", "[threads]") {
  pdsgen::SamplerParams params;
  params.extent = {256, 256, 1};
  params.radius = 3;
  const pdsgen::PointSet points = pdsgen::sample(params);
  for (const int threads : {1, 2, 4}) {
    INFO(threads << " threads");
    int calls = 0;
    const pdsgen::ProgressCallback stop_soon = [&](double) { return ++calls < 10; };
    CHECK_THROWS_MATCHES(pdsgen::rasterize_distance(points, stop_soon, threads), pdsgen::Error,
                         ErrorIs(pdsgen::ErrorCode::cancelled, {}, "rasterizing was cancelled"));
    CHECK(calls == 10);  // no call after the one that said stop
    calls = 0;
    CHECK_THROWS_WITH(pdsgen::rasterize_dots(points, stop_soon, threads),
                      "rasterizing was cancelled");
    CHECK(calls == 10);
    // A mask tall enough for slabs, cancelled in its void-and-cluster stages.
    pdsgen::ThresholdParams mask;
    mask.size = {256, 256, 1};
    mask.threads = threads;
    double last = 0;
    const pdsgen::ProgressCallback stop_late = [&](double fraction) {
      last = fraction;
      return fraction < 0.4;
    };
    CHECK_THROWS_MATCHES(pdsgen::threshold_mask(mask, stop_late), pdsgen::Error,
                         ErrorIs(pdsgen::ErrorCode::cancelled, {}, "mask generation cancelled"));
    CHECK(last >= 0.4);
    CHECK(last < 0.6);
  }
}

TEST_CASE("parallel_for: fixed parts, the lowest failing part's error, fewer threads",
          "[threads]") {
  using pdsgen::detail::parallel_for;
  using pdsgen::detail::Steps;
  SECTION("every unit exactly once, in parts that do not depend on the threads that started") {
    for (const int limit : {-1, 0, 1}) {
      pdsgen::detail::thread_start_limit = limit;
      std::vector<int> part_of(10, -1);
      std::atomic<int> parts{0};
      parallel_for(4, 10, {}, "cancelled",
                   [&](std::size_t begin, std::size_t end, const Steps& step) {
                     const int part = parts++;
                     for (std::size_t i = begin; i < end && step(); ++i)
                       part_of[i] = static_cast<int>(begin);
                     (void)part;
                   });
      pdsgen::detail::thread_start_limit = -1;
      CHECK(parts == 4);
      CHECK(part_of == std::vector<int>{0, 0, 2, 2, 2, 5, 5, 7, 7, 7});
    }
  }
  SECTION("fewer units than threads") {
    // No Catch assertions inside the bodies: Catch is not thread-safe.
    std::atomic<int> parts{0}, single{0};
    parallel_for(7, 3, {}, "cancelled", [&](std::size_t begin, std::size_t end, const Steps&) {
      ++parts;
      if (end == begin + 1) ++single;
    });
    CHECK(parts == 3);
    CHECK(single == 3);
  }
  SECTION("failing parts: the lowest one's error, once every thread has joined") {
    for (const int limit : {-1, 0}) {
      pdsgen::detail::thread_start_limit = limit;
      std::atomic<int> ended{0};
      CHECK_THROWS_WITH(
          parallel_for(3, 300, {}, "cancelled",
                       [&](std::size_t begin, std::size_t end, const Steps& step) {
                         // Parts 1 and 2 fail at once; part 1 is always taken before part 2.
                         if (begin > 0) {
                           ++ended;
                           throw std::runtime_error("part from " + std::to_string(begin));
                         }
                         for (std::size_t i = begin; i < end && step(); ++i) {
                         }
                         ++ended;
                       }),
          "part from 100");
      pdsgen::detail::thread_start_limit = -1;
      const int after = ended;
      CHECK(after >= 2);  // part 0 and part 1 at least, all ended before the throw
    }
  }
}
