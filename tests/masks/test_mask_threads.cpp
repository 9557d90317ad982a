// --threads through the command line: every mask kind writes the same bytes for 1, 2, 3, 4 and 7
// threads (2D and 3D, images with fewer rows than threads, --channels, --input), and bad counts
// are one-line usage errors. The library's side is tests/test_threads.cpp.
#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>
#include <vector>

#include "harness.h"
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

}  // namespace

TEST_CASE("every mask kind writes the same bytes for every thread count", "[threads]") {
  SECTION("threshold 2D, more rows than threads and fewer") {
    check_same_bytes({"--tile", "37x29", "--mask", "threshold"}, {"t.png", "t.exr"});
    check_same_bytes({"--tile", "40x3", "--mask", "threshold", "--type", "uint16"}, {"t.tif"});
    check_same_bytes({"--tile", "97x263", "--mask", "threshold", "--type", "uint16"}, {"t.tif"});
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
    check_same_bytes({"--tile", "29x11", "--radius", "1.5", "--mask", "dots", "--type", "uint16",
                      "--channels", "3"},
                     {"d.tif"});
    check_same_bytes({"--tile", "13x7x5", "--radius", "1.5", "--mask", "dots", "--type", "half"},
                     {"v_%02d.exr"});
    check_same_bytes({"--tile", "9x6x4", "--radius", "1.2", "--mask", "dots", "--layout", "atlas",
                      "--channels", "2"},
                     {"a.png"});
    TempDir input;
    pdsgen::test::write_file(input / "p.csv", "0.5,0.5\n10.25,2.5\n19.75,4.5\n3,1.5\n");
    check_same_bytes(
        {"--tile", "20x5", "--input", input / "p.csv", "--mask", "cells", "--channels", "2"},
        {"c.png"});
  }
}

TEST_CASE("bad --threads values are a usage error of one line", "[threads]") {
  for (const char* bad : {"0", "-2", "1025", "2.5", "x", ""}) {
    INFO(bad);
    const pdsgen::test::CliResult result = run_cli({"--tile", "16", "--threads", bad});
    CHECK(result.exit == ExitCode::usage);
    CHECK(result.err.rfind("pdsgen: --threads: ", 0) == 0);
    CHECK(std::count(result.err.begin(), result.err.end(), '\n') == 1);
  }
}
