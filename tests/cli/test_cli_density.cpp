// --density and --radius-map through the command line: how a map file is read (first channel,
// integer scales, slices, atlases), what the outputs record and hold (provenance, the radius
// column), and, end to end, the points themselves read back from the files: the conflict rule
// on every pair, the radii the map gives, empty regions, seams, a constant map's bytes.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "harness.h"
#include "spacing_map.h"

namespace {

using pdsgen::test::read_file;
using pdsgen::test::run_cli;
using pdsgen::test::TempDir;

// Writes a width x height image of `channels` interleaved values in `type` (values in [0, 1]
// for integer types, which OpenImageIO scales), independently of pdsgen's writers.
void write_image(const std::string& path, int width, int height, int channels, OIIO::TypeDesc type,
                 const std::vector<float>& values) {
  auto out = OIIO::ImageOutput::create(path);
  REQUIRE(out);
  REQUIRE(out->open(path, OIIO::ImageSpec(width, height, channels, type)));
  REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, values.data()));
  REQUIRE(out->close());
}

// A one-channel map whose texel (x, y) is f(x, y).
template <typename F>
void write_map(const std::string& path, int width, int height, OIIO::TypeDesc type, F f) {
  std::vector<float> values;
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) values.push_back(static_cast<float>(f(x, y)));
  write_image(path, width, height, 1, type, values);
}

pdsgen::cli::LoadedMap load(const std::string& path, int dimension, int atlas_depth = 0,
                            pdsgen::SpacingKind kind = pdsgen::SpacingKind::density) {
  pdsgen::SamplerParams params;
  params.dimension = dimension;
  return pdsgen::cli::load_spacing_map({path, kind, atlas_depth}, params, 0);
}

// A point list written as .csv with its header: one row of numbers per line.
struct Table {
  std::string header;
  std::vector<std::vector<double>> rows;
};

Table read_csv(const std::string& path) {
  Table table;
  std::istringstream in(read_file(path));
  std::getline(in, table.header);
  for (std::string line; std::getline(in, line);) {
    std::vector<double> row;
    std::istringstream fields(line);
    for (std::string field; std::getline(fields, field, ',');) {
      row.push_back(pdsgen::test::parse_double(field));
    }
    table.rows.push_back(row);
  }
  return table;
}

// The map's value at (x, y) as the contract defines it: texel centres at (i + 0.5) * extent /
// size, linear per axis, wrapping (periodic box).
double interpolate(const std::vector<double>& texels, int width, int height, double extent_x,
                   double extent_y, double x, double y) {
  const double u = x * width / extent_x - 0.5, v = y * height / extent_y - 0.5;
  const double fu = std::floor(u), fv = std::floor(v);
  const auto at = [&](long i, long j) {
    i = ((i % width) + width) % width;
    j = ((j % height) + height) % height;
    return texels[static_cast<std::size_t>(j * width + i)];
  };
  const long i = static_cast<long>(fu), j = static_cast<long>(fv);
  const double a = u - fu, b = v - fv;
  return (1 - a) * (1 - b) * at(i, j) + a * (1 - b) * at(i + 1, j) + (1 - a) * b * at(i, j + 1) +
         a * b * at(i + 1, j + 1);
}

double torus_distance(const std::vector<double>& p, const std::vector<double>& q,
                      const std::vector<double>& extent) {
  double sum = 0;
  for (std::size_t axis = 0; axis < extent.size(); ++axis) {
    double d = std::abs(p[axis] - q[axis]);
    d = std::min(d, extent[axis] - d);
    sum += d * d;
  }
  return std::sqrt(sum);
}

}  // namespace

TEST_CASE("a map is its file's first channel: integers as value / max, floats as stored",
          "[density]") {
  TempDir dir;
  // An RGB PNG: only red counts.
  std::vector<float> rgb;
  for (int i = 0; i < 6; ++i) rgb.insert(rgb.end(), {i / 5.0f, 0.5f, 1.0f});
  write_image(dir / "rgb.png", 3, 2, 3, OIIO::TypeDesc::UINT8, rgb);
  const auto png = load(dir / "rgb.png", 2);
  CHECK(png.map->size == std::array<std::size_t, 3>{3, 2, 1});
  CHECK(png.map->kind == pdsgen::SpacingKind::density);
  for (int i = 0; i < 6; ++i) {
    CHECK(png.map->values[i] == static_cast<float>(std::lround(i / 5.0 * 255) / 255.0));
  }
  CHECK(png.map->values[5] == 1.0f);  // 255 is density 1
  write_map(dir / "m16.png", 2, 2, OIIO::TypeDesc::UINT16,
            [](int x, int y) { return x + y < 2 ? 0 : 1; });
  CHECK(load(dir / "m16.png", 2).map->values == std::vector<float>{0, 0, 0, 1});
  write_map(dir / "f.exr", 2, 1, OIIO::TypeDesc::FLOAT, [](int x, int) { return x ? 3.25 : 0.1; });
  CHECK(load(dir / "f.exr", 2).map->values == std::vector<float>{0.1f, 3.25f});
  write_map(dir / "f.tif", 2, 1, OIIO::TypeDesc::FLOAT, [](int x, int) { return x ? 7.5 : 2; });
  const auto radii = load(dir / "f.tif", 2, 0, pdsgen::SpacingKind::radius);
  CHECK(radii.map->values == std::vector<float>{2, 7.5f});
  CHECK(radii.smallest_radius == 2);

  // 3D: slices, and an atlas of 3 slices (2 x 2 cells of 2 x 1 texels, the last empty).
  for (int z = 0; z < 3; ++z) {
    write_map(dir / ("s_" + std::to_string(z) + ".exr"), 2, 1, OIIO::TypeDesc::FLOAT,
              [z](int x, int) { return 10 * z + x; });
  }
  const auto slices = load(dir / "s_%d.exr", 3);
  CHECK(slices.map->size == std::array<std::size_t, 3>{2, 1, 3});
  CHECK(slices.map->values == std::vector<float>{0, 1, 10, 11, 20, 21});
  write_map(dir / "atlas.exr", 4, 2, OIIO::TypeDesc::FLOAT,
            [](int x, int y) { return 10 * (x / 2 + 2 * y) + x % 2; });
  const auto atlas = load(dir / "atlas.exr", 3, 3);
  CHECK(atlas.map->size == std::array<std::size_t, 3>{2, 1, 3});
  CHECK(atlas.map->values == slices.map->values);
}

TEST_CASE("the outputs of a map run record the map: file, size, texel hash, conflict rule",
          "[density]") {
  TempDir dir;
  write_map(dir / "ones.png", 5, 3, OIIO::TypeDesc::UINT8, [](int, int) { return 1.0; });
  write_map(dir / "ones.exr", 5, 3, OIIO::TypeDesc::FLOAT, [](int, int) { return 1.0; });
  write_map(dir / "other.exr", 5, 3, OIIO::TypeDesc::FLOAT,
            [](int x, int) { return x ? 1.0 : 0.5; });
  const std::vector<std::string> base{"--tile",     "40",  "--radius",     "3",
                                      "--conflict", "sum", "--radius-max", "5"};
  auto args = base;
  args.insert(args.end(),
              {"--density", dir / "ones.png", "-o", dir / "p.json", "-o", dir / "p.ply", "--json"});
  const auto result = run_cli(args);
  REQUIRE(result.exit == pdsgen::cli::ExitCode::success);
  const auto parameters = nlohmann::json::parse(read_file(dir / "p.json"))["parameters"];
  CHECK(parameters["density"] == dir / "ones.png");
  CHECK(parameters["map_size"] == nlohmann::json::array({5, 3}));
  CHECK(parameters["radius_max"] == 5);
  CHECK(parameters["conflict"] == "sum");
  const std::string hash = parameters["map_hash"];
  CHECK(hash.size() == 8 + 16);
  CHECK(hash.rfind("fnv1a64:", 0) == 0);
  CHECK(nlohmann::json::parse(result.out)["parameters"] == parameters);
  const std::string ply = read_file(dir / "p.ply");
  const std::string header = ply.substr(0, ply.find("end_header"));
  CHECK_THAT(header, Catch::Contains("comment pdsgen:density " + dir / "ones.png\n"));
  CHECK_THAT(header, Catch::Contains("comment pdsgen:map_size 5x3\n"));
  CHECK_THAT(header, Catch::Contains("comment pdsgen:map_hash " + hash + "\n"));
  CHECK_THAT(header, Catch::Contains("comment pdsgen:conflict sum\n"));
  CHECK_THAT(header, Catch::Contains("--density " + dir / "ones.png"));
  // The hash is of the texels: 8-bit 255 and float 1.0 are the same map, 0.5 another.
  CHECK(load(dir / "ones.exr", 2).hash == hash);
  CHECK(load(dir / "other.exr", 2).hash != hash);
}

TEST_CASE("points sampled with a density map keep the rule, the map's radii and its empty region",
          "[density][engine]") {
  TempDir dir;
  // 16 x 8 texels over a 64 x 48 tile: x < 4 texels empty, then a ramp from 0.2 to 1.
  const int width = 16, height = 8;
  std::vector<double> texels;
  write_map(dir / "ramp.exr", width, height, OIIO::TypeDesc::FLOAT, [&](int x, int) {
    texels.push_back(x < 4 ? 0.0 : 0.2 + 0.8 * (x - 4) / 11.0);
    return texels.back();
  });
  const double radius = 3, radius_max = 6;
  const std::vector<double> extent{64, 48};
  for (const std::string rule : {"max", "sum"}) {
    INFO("--conflict " << rule);
    const auto result =
        run_cli({"--tile", "64x48", "--radius", "3", "--radius-max", "6", "--density",
                 dir / "ramp.exr", "--conflict", rule, "-o", dir / "p.csv", "-o", dir / "p.json"});
    REQUIRE(result.exit == pdsgen::cli::ExitCode::success);
    CHECK(result.err.empty());
    const Table points = read_csv(dir / "p.csv");
    CHECK(points.header == "x,y,radius");
    REQUIRE(points.rows.size() > 20);
    const auto json = nlohmann::json::parse(read_file(dir / "p.json"));
    REQUIRE(json["radii"].size() == points.rows.size());
    std::size_t left = 0, right = 0, seam_pairs = 0, closer_than_max = 0;
    for (std::size_t i = 0; i < points.rows.size(); ++i) {
      const std::vector<double>& p = points.rows[i];
      REQUIRE(p.size() == 3);
      CHECK(json["radii"][i].get<double>() == p[2]);
      // The radius is the map's: radius / sqrt(w) capped at radius_max, and no point where w = 0.
      const double w = interpolate(texels, width, height, extent[0], extent[1], p[0], p[1]);
      CHECK(w > 0);
      CHECK(p[2] == Approx(std::min(radius / std::sqrt(w), radius_max)).epsilon(1e-6));
      (p[0] < 32 ? left : right) += 1;
      for (std::size_t j = 0; j < i; ++j) {
        const std::vector<double>& q = points.rows[j];
        const double d = torus_distance(p, q, extent);
        const double bound = rule == "max" ? std::max(p[2], q[2]) : (p[2] + q[2]) / 2;
        CHECK(d >= bound * (1 - 1e-12));
        if (d < std::max(p[2], q[2])) ++closer_than_max;
        // A neighbour across a seam of the periodic tile.
        if (d < 2 * radius_max && d < std::hypot(p[0] - q[0], p[1] - q[1]) - 1e-9) ++seam_pairs;
      }
    }
    // The left quarter of the tile (x < 16) is empty and the rest denser to the right.
    CHECK(right > 2 * left);
    CHECK(seam_pairs > 0);
    // Under 'sum' some pairs are closer than the larger radius, which 'max' forbids.
    CHECK((rule == "sum") == (closer_than_max > 0));
  }
}

TEST_CASE("a constant density map of 1 gives the bytes of the uniform run", "[density][engine]") {
  TempDir dir;
  write_map(dir / "one.png", 7, 5, OIIO::TypeDesc::UINT8, [](int, int) { return 1.0; });
  for (int z = 0; z < 2; ++z) {
    write_map(dir / ("one_" + std::to_string(z) + ".exr"), 3, 3, OIIO::TypeDesc::FLOAT,
              [](int, int) { return 1.0; });
  }
  const std::vector<std::vector<std::string>> cases{
      {"--tile", "96x64", "--radius", "3", "--seed", "5"},
      {"--tile", "96x64", "--radius", "3", "--boundary", "bounded"},
      {"--tile", "96x64", "--radius", "3", "--count", "100"},
      {"--tile", "20x24x16", "--radius", "2.5"},
  };
  for (const auto& uniform : cases) {
    const bool three_d = uniform[1].size() > 6;
    auto mapped = uniform;
    mapped.insert(mapped.end(), {"--density", three_d ? dir / "one_%d.exr" : dir / "one.png"});
    INFO(mapped.back());
    auto a = uniform, b = mapped;
    a.insert(a.end(), {"-o", dir / "a.npy"});
    b.insert(b.end(), {"-o", dir / "b.npy"});
    REQUIRE(run_cli(a).exit == pdsgen::cli::ExitCode::success);
    REQUIRE(run_cli(b).exit == pdsgen::cli::ExitCode::success);
    CHECK(read_file(dir / "a.npy").size() > 1000);
    CHECK(read_file(dir / "a.npy") == read_file(dir / "b.npy"));
  }
}

TEST_CASE("csv, json and ply carry a radius per point, txt and npy do not, and the csv reads back",
          "[density][engine]") {
  TempDir dir;
  write_map(dir / "r.exr", 4, 4, OIIO::TypeDesc::FLOAT, [](int x, int y) { return 2 + x + y; });
  const auto result =
      run_cli({"--tile", "40", "--radius-map", dir / "r.exr", "--normalize", "-o", dir / "p.csv",
               "-o", dir / "p.txt", "-o", dir / "p.npy", "-o", dir / "p.ply", "-o", dir / "m.png"});
  REQUIRE(result.exit == pdsgen::cli::ExitCode::success);
  const Table csv = read_csv(dir / "p.csv");
  CHECK(csv.header == "x,y,radius");
  REQUIRE(!csv.rows.empty());
  for (const auto& row : csv.rows) {
    // Coordinates normalised, radii in box units (2 to 8 here).
    CHECK(row[0] < 1);
    CHECK(row[2] >= 2);
    CHECK(row[2] <= 8);
  }
  const auto txt = pdsgen::test::lines_of(read_file(dir / "p.txt"));
  REQUIRE(txt.size() == csv.rows.size());
  CHECK(std::count(txt[0].begin(), txt[0].end(), ' ') == 1);
  const std::string ply = read_file(dir / "p.ply");
  CHECK_THAT(ply.substr(0, ply.find("end_header")),
             Catch::Contains("property float y\nproperty float radius\n"));
  // npy: the header's shape is (N, 2) and the file holds N * 2 doubles after it.
  const std::string npy = read_file(dir / "p.npy");
  CHECK_THAT(npy, Catch::Contains("(" + std::to_string(csv.rows.size()) + ", 2)"));
  // pdsgen reads its own csv back (the radius column is ignored): the same dots.
  REQUIRE(run_cli({"--tile", "40", "--radius-map", dir / "r.exr", "-o", dir / "q.csv"}).exit ==
          pdsgen::cli::ExitCode::success);
  REQUIRE(run_cli({"--tile", "40", "--input", dir / "q.csv", "-o", dir / "n.png"}).exit ==
          pdsgen::cli::ExitCode::success);
  const auto pixels = [](const std::string& path) {
    auto in = OIIO::ImageInput::open(path);
    std::vector<float> values(40 * 40);
    REQUIRE(in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, values.data()));
    return values;
  };
  const std::vector<float> sampled = pixels(dir / "m.png");
  CHECK(sampled == pixels(dir / "n.png"));
  // Distance and cells images of a map run are those of its points.
  for (const std::string mask : {"distance", "cells"}) {
    REQUIRE(run_cli({"--tile", "40", "--radius-map", dir / "r.exr", "--mask", mask, "-o",
                     dir / "a.exr"})
                .exit == pdsgen::cli::ExitCode::success);
    REQUIRE(run_cli({"--tile", "40", "--input", dir / "q.csv", "--mask", mask, "-o", dir / "b.exr"})
                .exit == pdsgen::cli::ExitCode::success);
    CHECK(pixels(dir / "a.exr") == pixels(dir / "b.exr"));
  }
  CHECK(std::count(sampled.begin(), sampled.end(), 1.0f) ==
        static_cast<std::ptrdiff_t>(csv.rows.size()));
}

TEST_CASE("a 3D map from slices or an atlas: every pair keeps its radius in a periodic volume",
          "[density][engine]") {
  TempDir dir;
  // Density 1 in slice 0, 0.3 in slice 1: the z axis interpolates between them (wrapping).
  for (int z = 0; z < 2; ++z) {
    write_map(dir / ("d_" + std::to_string(z) + ".png"), 2, 2, OIIO::TypeDesc::UINT8,
              [z](int, int) { return z ? 0.3 : 1.0; });
  }
  const auto result = run_cli({"--tile", "20x20x24", "--radius", "2.5", "--density",
                               dir / "d_%d.png", "-o", dir / "p.csv"});
  REQUIRE(result.exit == pdsgen::cli::ExitCode::success);
  const Table points = read_csv(dir / "p.csv");
  CHECK(points.header == "x,y,z,radius");
  REQUIRE(points.rows.size() > 50);
  const std::vector<double> extent{20, 20, 24};
  const double low = std::lround(0.3 * 255) / 255.0;
  for (std::size_t i = 0; i < points.rows.size(); ++i) {
    const auto& p = points.rows[i];
    // Slice centres at z = 6 and 18; linear between them, wrapping across z = 0.
    double t = std::abs(p[2] - 6) / 12;
    if (t > 1) t = 2 - t;
    const double w = (1 - t) * 1.0 + t * low;
    CHECK(p[3] == Approx(2.5 / std::cbrt(w)).epsilon(1e-6));
    for (std::size_t j = 0; j < i; ++j) {
      const auto& q = points.rows[j];
      CHECK(torus_distance(p, q, extent) >= std::max(p[3], q[3]) * (1 - 1e-12));
    }
  }
  // The same map as one atlas of 2 slices (2 columns, 1 row) gives the same points.
  write_map(dir / "atlas.png", 4, 2, OIIO::TypeDesc::UINT8,
            [](int x, int) { return x < 2 ? 1.0 : 0.3; });
  const std::vector<std::string> base{"--tile", "20x20x24", "--radius", "2.5", "-o"};
  auto slices = base, atlas = base;
  slices.insert(slices.end(), {dir / "s.npy", "--density", dir / "d_%d.png"});
  atlas.insert(atlas.end(), {dir / "a.npy", "--density", dir / "atlas.png", "--map-depth", "2"});
  REQUIRE(run_cli(slices).exit == pdsgen::cli::ExitCode::success);
  REQUIRE(run_cli(atlas).exit == pdsgen::cli::ExitCode::success);
  CHECK(read_file(dir / "s.npy") == read_file(dir / "a.npy"));
}
