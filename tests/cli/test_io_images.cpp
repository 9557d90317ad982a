// Image outputs read back with OpenImageIO: size, channel, sample type, the dots at exactly the
// pixels of the sampler's points, metadata without timestamps, and the 3D slice and atlas layouts.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <set>
#include <tuple>

#include "harness.h"
#include "pdsgen/version.h"

using pdsgen::test::run_cli;
using pdsgen::test::sample_for;
using pdsgen::test::TempDir;

namespace {

struct Image {
  OIIO::ImageSpec spec;
  std::vector<float> pixels;  // converted to float: 1.0 is the type's maximum
};

Image read_image(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  INFO(path << ": " << OIIO::geterror());
  REQUIRE(in);
  Image image;
  image.spec = in->spec();
  image.pixels.resize(static_cast<std::size_t>(image.spec.width) * image.spec.height *
                      image.spec.nchannels);
  REQUIRE(
      in->read_image(0, 0, 0, image.spec.nchannels, OIIO::TypeDesc::FLOAT, image.pixels.data()));
  return image;
}

using Pixel = std::tuple<int, int, int>;  // x, y, z

std::set<Pixel> pixels_of(const pdsgen::PointSet& points) {
  std::set<Pixel> pixels;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double* p = points.point(i);
    pixels.insert({static_cast<int>(std::floor(p[0])), static_cast<int>(std::floor(p[1])),
                   points.dimension == 3 ? static_cast<int>(std::floor(p[2])) : 0});
  }
  return pixels;
}

// Adds the lit pixels of the width x height block at (x0, y0) of `image` to `dots`, as slice z.
// A mask must hold only 0 and 1.
void collect_dots(const Image& image, int z, int x0, int y0, int width, int height,
                  std::set<Pixel>& dots) {
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float value =
          image.pixels[static_cast<std::size_t>(y0 + y) * image.spec.width + x0 + x];
      REQUIRE((value == 0.0f || value == 1.0f));
      if (value == 1.0f) dots.insert({x, y, z});
    }
  }
}

std::string attribute(const Image& image, const std::string& name) {
  const OIIO::ParamValue* value = image.spec.find_attribute(name);
  return value ? value->get_string() : std::string();
}

}  // namespace

TEST_CASE("2D images have one channel of the right type with dots exactly at the points") {
  struct Case {
    std::string name;
    std::string type;  // "" for the default
    OIIO::TypeDesc expected;
  };
  const std::vector<Case> cases{
      {"m.png", "", OIIO::TypeDesc::UINT8},      {"m.png", "uint16", OIIO::TypeDesc::UINT16},
      {"m.exr", "", OIIO::TypeDesc::HALF},       {"m.exr", "float", OIIO::TypeDesc::FLOAT},
      {"m.tif", "", OIIO::TypeDesc::UINT16},     {"m.tiff", "uint8", OIIO::TypeDesc::UINT8},
      {"m.tif", "float", OIIO::TypeDesc::FLOAT},
  };
  const std::vector<std::string> pattern{"--tile", "64x40", "--radius", "3", "--seed", "9"};
  const std::set<Pixel> expected = pixels_of(sample_for(pattern));
  REQUIRE(expected.size() > 50);
  for (const Case& c : cases) {
    INFO(c.name << " " << c.type);
    TempDir dir;
    std::vector<std::string> args = pattern;
    args.insert(args.end(), {"-o", dir / c.name});
    if (!c.type.empty()) args.insert(args.end(), {"--type", c.type});
    REQUIRE(run_cli(args).exit == pdsgen::cli::ExitCode::success);
    const Image image = read_image(dir / c.name);
    CHECK(image.spec.width == 64);
    CHECK(image.spec.height == 40);
    CHECK(image.spec.nchannels == 1);
    CHECK(image.spec.format == c.expected);
    std::set<Pixel> dots;
    collect_dots(image, 0, 0, 0, 64, 40, dots);
    CHECK(dots == expected);
  }
}

TEST_CASE("the example 512 half EXR at radius 4 has about 11400 dots") {
  TempDir dir;
  const std::vector<std::string> pattern{"--tile", "512", "--radius", "4"};
  REQUIRE(run_cli({"--tile", "512", "--radius", "4", "-o", dir / "mask.exr"}).exit ==
          pdsgen::cli::ExitCode::success);
  const Image image = read_image(dir / "mask.exr");
  CHECK(image.spec.width == 512);
  CHECK(image.spec.height == 512);
  CHECK(image.spec.format == OIIO::TypeDesc::HALF);
  std::set<Pixel> dots;
  collect_dots(image, 0, 0, 0, 512, 512, dots);
  // R = 4 > sqrt(2): no two points share a pixel, so dots and points agree one to one.
  CHECK(dots.size() == sample_for(pattern).size());
  CHECK(dots.size() > 11000);
  CHECK(dots.size() < 11800);
}

TEST_CASE("images carry the provenance and no timestamp") {
  TempDir dir;
  const std::vector<std::string> args{"--tile", "32",          "--radius", "3",
                                      "--seed", "77",          "-o",       dir / "m.exr",
                                      "-o",     dir / "m.png", "-o",       dir / "m.tif"};
  REQUIRE(run_cli(args).exit == pdsgen::cli::ExitCode::success);
  for (const std::string name : {"m.exr", "m.png", "m.tif"}) {
    INFO(name);
    const Image image = read_image(dir / name);
    CHECK(attribute(image, "Software") == "pdsgen " PDSGEN_VERSION_STRING);
    const std::string description = attribute(image, "ImageDescription");
    CHECK(description.find("seed=77\n") != std::string::npos);
    CHECK(description.find("radius=3\n") != std::string::npos);
    CHECK(description.find("tile=32x32\n") != std::string::npos);
    CHECK(description.find("command=pdsgen --tile 32 --radius 3 --seed 77 -o ") !=
          std::string::npos);
    CHECK(description.find("mask=dots\n") != std::string::npos);
    CHECK(image.spec.find_attribute("DateTime") == nullptr);
    if (name != "m.tif") {  // EXR attributes and PNG text chunks, one per field
      CHECK(attribute(image, "pdsgen:seed") == "77");
      CHECK(attribute(image, "pdsgen:radius") == "3");
      CHECK(attribute(image, "pdsgen:tile") == "32x32");
      CHECK(attribute(image, "pdsgen:command").rfind("pdsgen --tile 32", 0) == 0);
    }
  }
}

TEST_CASE("3D slices are one file per z with a printf counter and dots matching the points") {
  TempDir dir;
  const std::vector<std::string> pattern{"--tile", "16x12x8", "--radius", "2", "--seed", "3"};
  std::vector<std::string> args = pattern;
  args.insert(args.end(), {"-o", dir / "vol_%03d.png", "-o", dir / "v%d.exr"});
  REQUIRE(run_cli(args).exit == pdsgen::cli::ExitCode::success);
  std::vector<std::string> expected_files;
  for (int z = 0; z < 8; ++z) {
    expected_files.push_back("v" + std::to_string(z) + ".exr");
    expected_files.push_back("vol_00" + std::to_string(z) + ".png");
  }
  std::sort(expected_files.begin(), expected_files.end());
  CHECK(dir.list() == expected_files);

  const std::set<Pixel> expected = pixels_of(sample_for(pattern));
  const std::vector<std::pair<std::string, std::string>> series{{"vol_00", ".png"}, {"v", ".exr"}};
  for (const auto& [prefix, extension] : series) {
    std::set<Pixel> dots;
    for (int z = 0; z < 8; ++z) {
      const Image image = read_image(dir / (prefix + std::to_string(z) + extension));
      CHECK(image.spec.width == 16);
      CHECK(image.spec.height == 12);
      CHECK(attribute(image, "pdsgen:slice") == std::to_string(z));
      collect_dots(image, z, 0, 0, 16, 12, dots);
    }
    CHECK(dots == expected);
  }
}

TEST_CASE("3D atlas puts slices left to right and top to bottom in ceil(sqrt(D)) columns") {
  struct Case {
    int depth, columns, rows;
  };
  for (const Case& c : {Case{8, 3, 3}, Case{9, 3, 3}, Case{5, 3, 2}, Case{10, 4, 3}}) {
    INFO("depth " << c.depth);
    TempDir dir;
    const std::vector<std::string> pattern{"--tile", "16x12x" + std::to_string(c.depth), "--radius",
                                           "2"};
    std::vector<std::string> args = pattern;
    args.insert(args.end(), {"-o", dir / "atlas.tif", "--layout", "atlas"});
    REQUIRE(run_cli(args).exit == pdsgen::cli::ExitCode::success);
    CHECK(dir.list() == std::vector<std::string>{"atlas.tif"});
    const Image image = read_image(dir / "atlas.tif");
    CHECK(image.spec.width == 16 * c.columns);
    CHECK(image.spec.height == 12 * c.rows);
    std::set<Pixel> dots;
    for (int z = 0; z < c.depth; ++z) {
      collect_dots(image, z, (z % c.columns) * 16, (z / c.columns) * 12, 16, 12, dots);
    }
    CHECK(dots == pixels_of(sample_for(pattern)));
    // Cells past the last slice stay empty.
    std::set<Pixel> unused;
    for (int cell = c.depth; cell < c.columns * c.rows; ++cell) {
      collect_dots(image, cell, (cell % c.columns) * 16, (cell / c.columns) * 12, 16, 12, unused);
    }
    CHECK(unused.empty());
  }
}
