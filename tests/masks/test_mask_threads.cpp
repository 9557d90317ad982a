// --threads: every mask kind writes the same bytes for 1, 2, 3, 4 and 7 threads (2D and 3D,
// images with fewer rows than threads, --channels), the library's thread counts are validated,
// and parallel_for() stops on a cancellation, rethrows a body's failure and carries on with
// fewer threads when one cannot start. Built into a ThreadSanitizer run by .ci/run ("[threads]").
#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "harness.h"
#include "parallel.h"
#include "pdsgen/error.h"
#include "pdsgen/mask.h"

using pdsgen::cli::ExitCode;
using pdsgen::test::run_cli;
using pdsgen::test::TempDir;

namespace {

const std::vector<int> kThreadCounts{1, 2, 3, 4, 7};

// The raw bytes of every file a run with `threads` writes into `dir` (then removed), in name
// order. The same paths each time: the command, output names included, is in the files.
std::vector<std::string> outputs_with(const TempDir& dir, const std::vector<std::string>& args,
                                      const std::vector<std::string>& names, int threads) {
  std::vector<std::string> full = args;
  for (const std::string& name : names) full.insert(full.end(), {"-o", dir / name});
  full.insert(full.end(), {"--threads", std::to_string(threads), "-q"});
  const pdsgen::test::CliResult result = run_cli(full);
  INFO(result.err);
  REQUIRE(result.exit == ExitCode::success);
  std::vector<std::string> bytes;
  for (const std::string& name : dir.list()) {
    bytes.push_back(pdsgen::test::read_file(dir / name));
    std::filesystem::remove(dir / name);
  }
  REQUIRE(!bytes.empty());
  return bytes;
}

void check_same_bytes(const std::vector<std::string>& args, const std::vector<std::string>& names) {
  const TempDir dir;
  const std::vector<std::string> serial = outputs_with(dir, args, names, 1);
  for (const int threads : kThreadCounts) {
    INFO("--threads " << threads);
    CHECK(outputs_with(dir, args, names, threads) == serial);
  }
}

pdsgen::PointSet small_set(int dimension) {
  pdsgen::SamplerParams params;
  params.dimension = dimension;
  params.extent = {23, 5, 3};
  params.radius = 1.1;
  params.seed = 7;
  return pdsgen::sample(params);
}

}  // namespace

TEST_CASE("every mask kind writes the same bytes for every thread count", "[threads]") {
  SECTION("threshold 2D, more rows than threads and fewer") {
    check_same_bytes({"--tile", "37x29", "--mask", "threshold"}, {"t.png", "t.exr"});
    check_same_bytes({"--tile", "40x3", "--mask", "threshold", "--type", "uint16"}, {"t.tif"});
    check_same_bytes({"--tile", "64", "--mask", "threshold", "--radius", "5", "--channels", "2"},
                     {"t.exr"});
  }
  SECTION("threshold 3D, slices and atlas") {
    check_same_bytes({"--tile", "12x10x9", "--mask", "threshold"}, {"s_%02d.png", "s_%02d.exr"});
    check_same_bytes({"--tile", "9x6x2", "--mask", "threshold", "--layout", "atlas"}, {"a.png"});
  }
  SECTION("distance and cells 2D, periodic and bounded") {
    for (const char* mask : {"distance", "cells"}) {
      DYNAMIC_SECTION(mask) {
        check_same_bytes({"--tile", "53x41", "--radius", "2.5", "--mask", mask, "--type", "float"},
                         {"m.exr", "m.tif"});
        check_same_bytes({"--tile", "47x3", "--radius", "1.2", "--mask", mask, "--boundary",
                          "bounded", "--channels", "3"},
                         {"m.png"});
      }
    }
  }
  SECTION("distance and cells 3D") {
    for (const char* mask : {"distance", "cells"}) {
      DYNAMIC_SECTION(mask) {
        check_same_bytes({"--tile", "17x9x6", "--radius", "1.5", "--mask", mask, "--type", "half"},
                         {"v_%02d.exr"});
        check_same_bytes(
            {"--tile", "8x3x2", "--radius", "0.9", "--mask", mask, "--layout", "atlas"}, {"a.png"});
      }
    }
  }
  SECTION("dots, and --input") {
    check_same_bytes({"--tile", "31x17", "--radius", "2", "--mask", "dots"}, {"d.png"});
    TempDir input;
    pdsgen::test::write_file(input / "p.csv", "0.5,0.5\n10.25,2.5\n19.75,4.5\n3,1.5\n");
    check_same_bytes(
        {"--tile", "20x5", "--input", input / "p.csv", "--mask", "cells", "--channels", "2"},
        {"c.png"});
  }
}

TEST_CASE("the library gives the same images and masks for every thread count", "[threads]") {
  for (const int dimension : {2, 3}) {
    const pdsgen::PointSet points = small_set(dimension);
    const std::vector<float> distance = pdsgen::rasterize_distance(points);
    const std::vector<float> cells = pdsgen::rasterize_cells(points, 5);
    pdsgen::ThresholdParams params;
    params.dimension = dimension;
    params.size = {23, 5, 3};
    const std::vector<std::uint32_t> rank = pdsgen::threshold_mask(params).rank;
    for (const int threads : kThreadCounts) {
      INFO(dimension << "D, " << threads << " threads");
      CHECK(pdsgen::rasterize_distance(points, {}, threads) == distance);
      CHECK(pdsgen::rasterize_cells(points, 5, {}, threads) == cells);
      params.threads = threads;
      CHECK(pdsgen::threshold_mask(params).rank == rank);
    }
  }
}

TEST_CASE("thread counts outside 1 to kMaxThreads are refused, naming the field", "[threads]") {
  const pdsgen::PointSet points = small_set(2);
  for (const int threads : {0, -1, pdsgen::kMaxThreads + 1}) {
    INFO(threads);
    try {
      pdsgen::rasterize_distance(points, {}, threads);
      FAIL("no error");
    } catch (const pdsgen::Error& e) {
      CHECK(e.code() == pdsgen::ErrorCode::invalid_argument);
      CHECK(e.field() == "threads");
      CHECK(std::string(e.what()) == "threads: must be 1 to 1024, got " + std::to_string(threads));
    }
    pdsgen::ThresholdParams mask;
    mask.threads = threads;
    CHECK_THROWS_AS(mask.validate(), pdsgen::Error);
    pdsgen::SamplerParams sampler;
    sampler.threads = threads;
    CHECK_THROWS_AS(sampler.validate(), pdsgen::Error);
  }
  for (const char* bad : {"0", "-2", "1025", "2.5", "x", ""}) {
    INFO(bad);
    const pdsgen::test::CliResult result = run_cli({"--tile", "16", "--threads", bad});
    CHECK(result.exit == ExitCode::usage);
    CHECK(result.err.rfind("pdsgen: --threads: ", 0) == 0);
    CHECK(std::count(result.err.begin(), result.err.end(), '\n') == 1);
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
    try {
      pdsgen::rasterize_distance(points, stop_soon, threads);
      FAIL("not cancelled");
    } catch (const pdsgen::Error& e) {
      CHECK(e.code() == pdsgen::ErrorCode::cancelled);
      CHECK(std::string(e.what()) == "rasterizing was cancelled");
    }
    CHECK(calls == 10);  // no call after the one that said stop
    calls = 0;
    pdsgen::ThresholdParams mask;
    mask.size = {128, 128, 1};
    mask.threads = threads;
    CHECK_THROWS_AS(pdsgen::threshold_mask(mask, stop_soon), pdsgen::Error);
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
    std::atomic<int> parts{0};
    parallel_for(7, 3, {}, "cancelled", [&](std::size_t begin, std::size_t end, const Steps&) {
      CHECK(end == begin + 1);
      ++parts;
    });
    CHECK(parts == 3);
  }
  SECTION("failing parts: the lowest one's error, once every thread has joined") {
    for (const int limit : {-1, 0}) {
      pdsgen::detail::thread_start_limit = limit;
      std::atomic<int> ended{0};
      try {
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
                     });
        FAIL("no error");
      } catch (const std::runtime_error& e) {
        CHECK(std::string(e.what()) == "part from 100");
      }
      pdsgen::detail::thread_start_limit = -1;
      const int after = ended;
      CHECK(after >= 2);  // part 0 and part 1 at least, all ended before the throw
    }
  }
}
