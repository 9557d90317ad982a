// --mask threshold/distance/cells and --channels through the command line: exact permutation
// and flat histograms in every type, same bytes run after run, 3D slices and atlas, channel
// independence, and the usage errors of the new options.
#include <OpenImageIO/imageio.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <set>

#include "harness.h"
#include "raw_images.h"
#include "run.h"

using pdsgen::cli::ExitCode;
using pdsgen::test::run_cli;
using pdsgen::test::TempDir;

namespace {

struct Image {
  int width = 0, height = 0, channels = 0;
  std::vector<float> pixels;       // as float, 1.0 the type's maximum
  std::vector<std::uint32_t> raw;  // integer types: the stored levels
  std::string description;
};

Image read_image(const std::string& path, bool integer = false) {
  auto in = OIIO::ImageInput::open(path);
  INFO(path << ": " << OIIO::geterror());
  REQUIRE(in);
  const OIIO::ImageSpec& spec = in->spec();
  Image image;
  image.width = spec.width;
  image.height = spec.height;
  image.channels = spec.nchannels;
  image.description = spec.get_string_attribute("ImageDescription");
  const std::size_t n = static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels;
  image.pixels.resize(n);
  REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data()));
  if (integer) {
    image.raw.resize(n);
    REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT32, image.raw.data()));
    // UINT32 reads scale to 2^32-1; map back to the file's levels.
    const double levels = spec.format == OIIO::TypeDesc::UINT8 ? 255.0 : 65535.0;
    for (std::size_t i = 0; i < n; ++i) {
      image.raw[i] = static_cast<std::uint32_t>(std::lround(image.pixels[i] * levels));
    }
  }
  return image;
}

// Every level of `levels` holds N / levels pixels, +-1 (levels absent from the image included
// when N >= levels).
void check_flat(const std::vector<std::uint32_t>& values, std::uint32_t levels) {
  std::map<std::uint32_t, std::size_t> histogram;
  for (std::uint32_t v : values) ++histogram[v];
  const double expected = static_cast<double>(values.size()) / levels;
  std::size_t worst_low = values.size(), worst_high = 0;
  for (std::uint32_t level = 0; level < levels; ++level) {
    const std::size_t count = histogram.count(level) ? histogram[level] : 0;
    worst_low = std::min(worst_low, count);
    worst_high = std::max(worst_high, count);
  }
  INFO("expected " << expected << " per level, got " << worst_low << " to " << worst_high);
  CHECK(static_cast<double>(worst_low) >= std::floor(expected) - 1e-9);
  CHECK(static_cast<double>(worst_high) <= std::ceil(expected) + 1e-9);
}

double correlation(const std::vector<float>& pixels, int channels, int a, int b) {
  const std::size_t n = pixels.size() / channels;
  double ma = 0, mb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ma += pixels[i * channels + a];
    mb += pixels[i * channels + b];
  }
  ma /= n;
  mb /= n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double da = pixels[i * channels + a] - ma, db = pixels[i * channels + b] - mb;
    sab += da * db;
    saa += da * da;
    sbb += db * db;
  }
  return sab / std::sqrt(saa * sbb);
}

}  // namespace

TEST_CASE("threshold masks hold exact flat levels in uint8 and uint16") {
  TempDir dir;
  // 256^2 in uint16: every level once; 200x120 in uint8: 93.75 pixels per level; 300x300 in
  // uint16: 1.37 per level, so levels hold 1 or 2.
  struct Case {
    std::string tile, file, type;
    std::uint32_t levels;
  };
  const Case cases[] = {{"256", "a.png", "uint16", 65536},
                        {"200x120", "b.png", "uint8", 256},
                        {"300", "c.tif", "uint16", 65536},
                        {"64x48", "d.tif", "uint8", 256}};
  for (const Case& c : cases) {
    INFO(c.tile << " " << c.type);
    REQUIRE(run_cli({"--tile", c.tile, "--mask", "threshold", "--type", c.type, "-o", dir / c.file})
                .exit == ExitCode::success);
    const Image image = read_image(dir / c.file, true);
    CHECK(image.channels == 1);
    check_flat(image.raw, c.levels);
  }
}

TEST_CASE("threshold masks in half and float hold (rank + 0.5) / N for a permutation") {
  TempDir dir;
  // Half holds 11 significant bits: at 32x32 every (rank + 0.5) / 1024 is exact and distinct.
  REQUIRE(run_cli({"--tile", "32", "--mask", "threshold", "-o", dir / "h.exr"}).exit ==
          ExitCode::success);
  REQUIRE(
      run_cli({"--tile", "96x80", "--mask", "threshold", "--type", "float", "-o", dir / "f.exr"})
          .exit == ExitCode::success);
  for (const auto& [file, n] : {std::pair<std::string, std::size_t>{"h.exr", 1024},
                                std::pair<std::string, std::size_t>{"f.exr", 96 * 80}}) {
    const Image image = read_image(dir / file);
    REQUIRE(image.pixels.size() == n);
    std::set<std::uint32_t> ranks;
    std::size_t off_grid = 0;
    for (float v : image.pixels) {
      const double rank = v * static_cast<double>(n) - 0.5;
      off_grid += std::abs(rank - std::round(rank)) > 1e-3;
      ranks.insert(static_cast<std::uint32_t>(std::lround(rank)));
    }
    INFO(file);
    CHECK(off_grid == 0);
    CHECK(ranks.size() == n);
    CHECK(*ranks.rbegin() == n - 1);
  }
}

TEST_CASE("a type that cannot keep every threshold rank distinct is warned about per file") {
  TempDir dir;
  // Half (11 significant bits): 89 x 23 = 2047 pixels keep distinct values, 64 x 32 = 2048 do
  // not (read back raw, through OpenEXR). One warning line, naming the file, exactly then.
  for (const auto& [tile, merges] : {std::pair<std::string, bool>{"89x23", false},
                                     std::pair<std::string, bool>{"64x32", true}}) {
    INFO(tile);
    const auto result =
        run_cli({"--tile", tile, "--mask", "threshold", "--type", "half", "-o", dir / "h.exr"});
    REQUIRE(result.exit == ExitCode::success);
    const pdsgen::test::RawImage image = pdsgen::test::read_exr_raw(dir / "h.exr");
    REQUIRE(image.bits == 16);
    const std::set<double> distinct(image.samples.begin(), image.samples.end());
    CHECK((distinct.size() < image.samples.size()) == merges);
    CHECK(pdsgen::test::count_lines(result.err) == (merges ? 1 : 0));
    CHECK((result.err.find("warning: " + dir / "h.exr" + ": half") != std::string::npos) == merges);
  }
  // Without --type a threshold EXR is float (EXR's default half is for the other masks), so the
  // default keeps every rank distinct and says nothing.
  {
    const auto result = run_cli({"--tile", "64x32", "--mask", "threshold", "-o", dir / "d.exr"});
    REQUIRE(result.exit == ExitCode::success);
    const pdsgen::test::RawImage image = pdsgen::test::read_exr_raw(dir / "d.exr");
    CHECK(image.bits == 32);
    const std::set<double> distinct(image.samples.begin(), image.samples.end());
    CHECK(distinct.size() == image.samples.size());
    CHECK(result.err.empty());
  }
  // Float (24 bits): from 2^24 pixels on, (r + 0.5) / N for r = 2^23 + 1 and 2^23 + 2 lie
  // halfway on both sides of one float and both round to it (ties to even). Too large to build
  // here: the warnings of the parsed options, which run() prints before it builds anything.
  const double n = 16777216.0;
  CHECK(static_cast<float>((8388609 + 0.5) / n) == static_cast<float>((8388610 + 0.5) / n));
  auto warned = [](std::vector<std::string> args) {
    return pdsgen::cli::warnings(pdsgen::test::parse_ok(args));
  };
  const std::string two = warned(
      {"--tile", "4096", "--mask", "threshold", "--type", "float", "-o", "f.exr", "-o", "g.tif"});
  CHECK(pdsgen::test::count_lines(two) == 2);
  CHECK(two.find("f.exr: float") != std::string::npos);
  CHECK(two.find("g.tif: float") != std::string::npos);
  CHECK(pdsgen::test::count_lines(warned({"--tile", "256x256x256", "--mask", "threshold", "--type",
                                          "float", "-o", "v.exr", "--layout", "atlas"})) == 1);
  // 4095 x 4097 = 2^24 - 1 pixels: still distinct. Integer types hold levels, not ranks; dots
  // have no ranks; --quiet silences warnings.
  CHECK(warned({"--tile", "4095x4097", "--mask", "threshold", "--type", "float", "-o", "f.exr"})
            .empty());
  CHECK(
      warned({"--tile", "4096", "--mask", "threshold", "--type", "uint16", "-o", "f.png"}).empty());
  CHECK(warned({"--tile", "64", "--radius", "3", "-o", "d.exr"}).empty());
  CHECK(warned({"--tile", "64", "--mask", "threshold", "-q", "-o", "h.exr"}).empty());
}

TEST_CASE("the same mask command gives the same bytes; another seed does not") {
  TempDir dir;
  for (const std::string mask : {"threshold", "distance", "cells"}) {
    INFO(mask);
    const std::vector<std::string> base{"--tile", "48x40", "--radius", "3", "--mask", mask};
    auto with = [&](std::vector<std::string> extra) {
      std::vector<std::string> args = base;
      args.insert(args.end(), extra.begin(), extra.end());
      return args;
    };
    // The same path twice: the command line is part of the metadata.
    REQUIRE(run_cli(with({"-o", dir / "m.png"})).exit == ExitCode::success);
    const std::string first = pdsgen::test::read_file(dir / "m.png");
    REQUIRE(run_cli(with({"-o", dir / "m.png"})).exit == ExitCode::success);
    CHECK(first == pdsgen::test::read_file(dir / "m.png"));
    REQUIRE(run_cli(with({"--seed", "2", "-o", dir / "m.png"})).exit == ExitCode::success);
    CHECK(first != pdsgen::test::read_file(dir / "m.png"));
  }
}

TEST_CASE("3D threshold masks as slices and as an atlas hold the same permutation") {
  TempDir dir;
  const std::vector<std::string> base{"--tile",    "12x10x5", "--mask",
                                      "threshold", "--type",  "float"};
  auto args = base;
  args.insert(args.end(), {"-o", dir / "s_%d.exr"});
  REQUIRE(run_cli(args).exit == ExitCode::success);
  args = base;
  args.insert(args.end(), {"--layout", "atlas", "-o", dir / "atlas.exr"});
  REQUIRE(run_cli(args).exit == ExitCode::success);
  const Image atlas = read_image(dir / "atlas.exr");
  // ceil(sqrt(5)) = 3 columns, 2 rows; the sixth cell is empty (0).
  REQUIRE(atlas.width == 36);
  REQUIRE(atlas.height == 20);
  std::set<long> ranks;
  const std::size_t n = 12 * 10 * 5;
  for (int z = 0; z < 5; ++z) {
    const Image slice = read_image(dir / ("s_" + std::to_string(z) + ".exr"));
    REQUIRE(slice.width == 12);
    REQUIRE(slice.height == 10);
    for (int y = 0; y < 10; ++y) {
      for (int x = 0; x < 12; ++x) {
        const float v = slice.pixels[y * 12 + x];
        CHECK(v ==
              atlas.pixels[(static_cast<std::size_t>(z / 3) * 10 + y) * 36 + (z % 3) * 12 + x]);
        ranks.insert(std::lround(v * static_cast<double>(n) - 0.5));
      }
    }
  }
  CHECK(ranks.size() == n);
  CHECK(atlas.description.find("mask=threshold\n") != std::string::npos);
}

TEST_CASE("channels hold independent patterns") {
  TempDir dir;
  // Threshold masks: independent permutations of N = 512^2 pixels have correlations with a
  // standard deviation of 1/sqrt(N) = 0.002, so 0.01 is five of them.
  REQUIRE(run_cli({"--tile", "512", "--mask", "threshold", "--channels", "4", "--type", "float",
                   "-o", dir / "t.exr"})
              .exit == ExitCode::success);
  const Image t = read_image(dir / "t.exr");
  REQUIRE(t.channels == 4);
  for (int a = 0; a < 4; ++a) {
    for (int b = a + 1; b < 4; ++b) {
      INFO("channels " << a << " " << b);
      CHECK(std::abs(correlation(t.pixels, 4, a, b)) < 0.01);
    }
  }
  // Dots and distance: four sampled sets. The distance field is smooth over about R pixels,
  // which widens the spread to roughly R / sqrt(N) ~ 0.008 at R = 4 for N = 512^2; the dots
  // are nearly independent pixels (spread ~ 0.002).
  for (const std::string mask : {"dots", "distance"}) {
    REQUIRE(run_cli({"--tile", "512", "--radius", mask == "dots" ? "4" : "2", "--mask", mask,
                     "--channels", "3", "--type", "float", "-o", dir / (mask + ".exr")})
                .exit == ExitCode::success);
    const Image image = read_image(dir / (mask + ".exr"));
    REQUIRE(image.channels == 3);
    for (int a = 0; a < 3; ++a) {
      for (int b = a + 1; b < 3; ++b) {
        INFO(mask << " channels " << a << " " << b);
        CHECK(std::abs(correlation(image.pixels, 3, a, b)) < 0.01);
      }
    }
  }
  // Channel 0 is the single-channel pattern of the same seed.
  REQUIRE(
      run_cli({"--tile", "512", "--radius", "4", "-o", dir / "one.exr", "--type", "float"}).exit ==
      ExitCode::success);
  const Image one = read_image(dir / "one.exr");
  const Image dots = read_image(dir / "dots.exr");
  std::size_t differ = 0;
  for (std::size_t i = 0; i < one.pixels.size(); ++i) differ += one.pixels[i] != dots.pixels[i * 3];
  CHECK(differ == 0);
}

TEST_CASE("distance masks: pixels in float, d / R clamped to 1 in integer types") {
  TempDir dir;
  REQUIRE(run_cli({"--tile", "64", "--radius", "5", "--mask", "distance", "--type", "float", "-o",
                   dir / "d.exr"})
              .exit == ExitCode::success);
  REQUIRE(
      run_cli({"--tile", "64", "--radius", "5", "--mask", "distance", "-o", dir / "d.png"}).exit ==
      ExitCode::success);
  const Image f = read_image(dir / "d.exr");
  const Image u = read_image(dir / "d.png");
  float largest = 0;
  std::size_t mismatched = 0;
  for (std::size_t i = 0; i < f.pixels.size(); ++i) {
    largest = std::max(largest, f.pixels[i]);
    const double expected = std::min(1.0, f.pixels[i] / 5.0);
    mismatched += std::abs(u.pixels[i] - expected) > 0.5 / 255 + 1e-6;
  }
  // A maximal set of radius 5 leaves no pixel centre farther than 5 from a point.
  CHECK(largest > 1.0f);
  CHECK(largest <= 5.0f);
  CHECK(mismatched == 0);
}

TEST_CASE("usage errors of the mask options exit 2 and name the option") {
  struct Case {
    std::vector<std::string> args;
    std::string option;
  };
  const Case cases[] = {
      {{"--mask", "threshold", "-o", "x.csv"}, "--mask"},
      {{"--mask", "threshold", "--time", "1", "-o", "x.png"}, "--mask"},
      {{"--mask", "threshold", "--boundary", "bounded", "-o", "x.png"}, "--mask"},
      {{"--mask", "threshold", "--radius", "1", "-o", "x.png"}, "--radius"},
      {{"--mask", "threshold", "--tile", "10.5", "-o", "x.png"}, "--tile"},
      {{"--channels", "5", "-o", "x.png"}, "--channels"},
      {{"--channels", "0", "-o", "x.png"}, "--channels"},
      {{"--input", "p.csv", "--mask", "threshold", "-o", "x.png"}, "--input"},
      {{"--input", "p.csv", "--channels", "2", "-o", "x.png"}, "--channels"},
      {{"--input", "p.csv", "--count", "3", "-o", "x.png"}, "--input"},
  };
  for (const Case& c : cases) {
    const auto result = run_cli(c.args);
    INFO(result.err);
    CHECK(result.exit == ExitCode::usage);
    CHECK(result.err.find(c.option) != std::string::npos);
  }
}
