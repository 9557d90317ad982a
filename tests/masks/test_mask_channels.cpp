// What every channel of a mask file holds, read the way an engine reads it (raw_images.h:
// libpng, libtiff, OpenEXR, no alpha handling): for every format x channel count x type, each
// channel is exactly the pattern asked for (a threshold mask's levels, or the one-channel image
// of that channel's seed), channel 0 is the one-channel mask of the same seed, and the channels
// differ. OpenImageIO's PNG writer once divided 2- and 4-channel PNGs by their last channel;
// reading back through OpenImageIO multiplied again and hid it.
#include <Imath/half.h>
#include <tiffio.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <set>

#include "harness.h"
#include "pdsgen/mask.h"
#include "raw_images.h"

using pdsgen::cli::ExitCode;
using pdsgen::test::RawImage;
using pdsgen::test::read_raw;
using pdsgen::test::run_cli;
using pdsgen::test::TempDir;

namespace {

struct FormatType {
  std::string extension, type;
  int bits;
  bool floating;
};

// Every type each format accepts (formats.cpp: PNG uint8/16, TIFF uint8/16/float, EXR half/float).
const FormatType kFormatTypes[] = {{"png", "uint8", 8, false}, {"png", "uint16", 16, false},
                                   {"tif", "uint8", 8, false}, {"tif", "uint16", 16, false},
                                   {"tif", "float", 32, true}, {"exr", "half", 16, true},
                                   {"exr", "float", 32, true}};

constexpr std::uint64_t kSeed = 5;

std::string seed_text(int channel) {
  return std::to_string(pdsgen::cli::channel_seed(kSeed, channel));
}

RawImage write_and_read(const TempDir& dir, std::vector<std::string> args,
                        const std::string& name) {
  args.insert(args.end(), {"-o", dir / name});
  const auto result = run_cli(args);
  INFO(result.err);
  REQUIRE(result.exit == ExitCode::success);
  return read_raw(dir / name);
}

// The sample a threshold rank becomes in a file of `ft`'s type.
double expected_sample(std::uint32_t rank, std::size_t n, const FormatType& ft) {
  if (ft.type == "uint8") return pdsgen::rank_level(rank, n, 256);
  if (ft.type == "uint16") return pdsgen::rank_level(rank, n, 65536);
  const auto value = static_cast<float>(pdsgen::rank_value(rank, n));
  return ft.type == "half" ? static_cast<float>(Imath::half(value)) : value;
}

std::size_t differing(const std::vector<double>& a, const std::vector<double>& b) {
  std::size_t count = 0;
  for (std::size_t i = 0; i < a.size(); ++i) count += a[i] != b[i];
  return count;
}

// No channel may be declared alpha: an engine would treat it as coverage and the colours as
// premultiplied (or not) by it.
void check_no_alpha(const RawImage& image, const FormatType& ft) {
  if (ft.extension == "tif") {
    for (int e : image.extra_samples) CHECK(e == EXTRASAMPLE_UNSPECIFIED);
  }
}

}  // namespace

TEST_CASE("every channel of a threshold mask holds its exact levels in every format and type") {
  TempDir dir;
  // 48 x 40 = 1920 pixels: not square (a transposition shows), 7.5 pixels per uint8 level, and
  // few enough for half to hold every (rank + 0.5) / N distinctly.
  const std::vector<std::string> base{"--tile",    "48x40",  "--mask",
                                      "threshold", "--seed", std::to_string(kSeed)};
  const std::size_t n = 48 * 40;
  std::vector<pdsgen::ThresholdMask> masks;
  for (int k = 0; k < 4; ++k) {
    pdsgen::ThresholdParams params = pdsgen::test::parse_ok(base).threshold;
    params.seed = pdsgen::cli::channel_seed(kSeed, k);
    masks.push_back(pdsgen::threshold_mask(params));
  }
  for (const FormatType& ft : kFormatTypes) {
    RawImage one;
    for (int channels = 1; channels <= 4; ++channels) {
      INFO(ft.extension << " " << ft.type << " with " << channels << " channels");
      std::vector<std::string> args = base;
      args.insert(args.end(), {"--type", ft.type, "--channels", std::to_string(channels)});
      const RawImage image =
          write_and_read(dir, args, "m" + std::to_string(channels) + ft.type + "." + ft.extension);
      REQUIRE(image.width == 48);
      REQUIRE(image.height == 40);
      REQUIRE(image.channels == channels);
      CHECK(image.bits == ft.bits);
      CHECK(image.floating == ft.floating);
      check_no_alpha(image, ft);
      if (channels == 1) one = image;
      for (int k = 0; k < channels; ++k) {
        INFO("channel " << k);
        const std::vector<double> values = image.channel(k);
        std::size_t wrong = 0;
        for (std::size_t i = 0; i < n; ++i) {
          wrong += values[i] != expected_sample(masks[k].rank[i], n, ft);
        }
        CHECK(wrong == 0);
        // Independently of the ranks: uint8 levels are flat (7 or 8 pixels each), every other
        // type holds N distinct values.
        std::multiset<double> seen(values.begin(), values.end());
        if (ft.type == "uint8") {
          for (int level = 0; level < 256; ++level) {
            const std::size_t count = seen.count(level);
            CHECK((count == 7 || count == 8));
          }
        } else {
          CHECK(std::set<double>(values.begin(), values.end()).size() == n);
        }
        for (int j = 0; j < k; ++j) {
          // Two independent permutations agree on a pixel about once in N (a level in 256).
          INFO("against channel " << j);
          CHECK(differing(values, image.channel(j)) > n * 9 / 10);
        }
      }
      CHECK(differing(image.channel(0), one.channel(0)) == 0);
    }
  }
}

TEST_CASE("every channel of dot, distance and cell masks is the one-channel image of its seed") {
  TempDir dir;
  for (const std::string mask : {"dots", "distance", "cells"}) {
    for (const FormatType& ft : kFormatTypes) {
      const std::vector<std::string> base{"--tile", "48x40",  "--radius", "3",     "--mask",
                                          mask,     "--type", ft.type,    "--seed"};
      // The one-channel image of each channel's seed.
      std::vector<RawImage> single;
      for (int k = 0; k < 4; ++k) {
        std::vector<std::string> args = base;
        args.push_back(seed_text(k));
        single.push_back(write_and_read(dir, args, "s" + std::to_string(k) + "." + ft.extension));
      }
      for (int channels : {2, 3, 4}) {
        INFO(mask << " " << ft.extension << " " << ft.type << " with " << channels << " channels");
        std::vector<std::string> args = base;
        args.insert(args.end(), {std::to_string(kSeed), "--channels", std::to_string(channels)});
        const RawImage image = write_and_read(dir, args, "m." + ft.extension);
        REQUIRE(image.channels == channels);
        check_no_alpha(image, ft);
        for (int k = 0; k < channels; ++k) {
          INFO("channel " << k);
          CHECK(differing(image.channel(k), single[k].channel(0)) == 0);
          for (int j = 0; j < k; ++j) CHECK(differing(image.channel(k), image.channel(j)) > 0);
        }
        if (mask == "dots") {
          // 0 or the type's maximum, nothing between (a divided dot would be in between).
          const double top = ft.floating ? 1.0 : std::pow(2.0, ft.bits) - 1;
          std::size_t other = 0;
          for (double v : image.samples) other += v != 0 && v != top;
          CHECK(other == 0);
        }
      }
    }
  }
}

TEST_CASE("3D threshold masks keep every channel in slices and atlases") {
  TempDir dir;
  const std::vector<std::string> base{"--tile", "8x6x4",  "--mask", "threshold",
                                      "--type", "uint16", "--seed", std::to_string(kSeed)};
  pdsgen::ThresholdParams params = pdsgen::test::parse_ok(base).threshold;
  const std::size_t n = 8 * 6 * 4;
  for (int channels : {2, 4}) {
    std::vector<std::string> slices = base, atlas = base;
    slices.insert(slices.end(), {"--channels", std::to_string(channels), "-o", dir / "v_%d.png"});
    atlas.insert(atlas.end(), {"--channels", std::to_string(channels), "--layout", "atlas", "-o",
                               dir / "atlas.png"});
    REQUIRE(run_cli(slices).exit == ExitCode::success);
    REQUIRE(run_cli(atlas).exit == ExitCode::success);
    const RawImage a = pdsgen::test::read_png_raw(dir / "atlas.png");
    REQUIRE(a.width == 16);  // 2 x 2 cells of 8 x 6
    REQUIRE(a.height == 12);
    REQUIRE(a.channels == channels);
    for (int k = 0; k < channels; ++k) {
      params.seed = pdsgen::cli::channel_seed(kSeed, k);
      const pdsgen::ThresholdMask mask = pdsgen::threshold_mask(params);
      std::size_t wrong = 0;
      for (int z = 0; z < 4; ++z) {
        const RawImage s = pdsgen::test::read_png_raw(dir / ("v_" + std::to_string(z) + ".png"));
        REQUIRE(s.channels == channels);
        for (int y = 0; y < 6; ++y) {
          for (int x = 0; x < 8; ++x) {
            const double expected = pdsgen::rank_level(mask.rank[(z * 6 + y) * 8 + x], n, 65536);
            wrong += s.at(x, y, k) != expected;
            wrong += a.at((z % 2) * 8 + x, (z / 2) * 6 + y, k) != expected;
          }
        }
      }
      INFO(channels << " channels, channel " << k);
      CHECK(wrong == 0);
    }
  }
}
