// --input: a point list written by pdsgen and read back rasterizes to the same image as the
// sampled set (every reader), hand-written files in each format, and the error messages (file,
// line or vertex or row, what is wrong) with their exit codes.
#include <OpenImageIO/imageio.h>

#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>

#include "harness.h"
#include "pdsgen/io/read_points.h"

using pdsgen::cli::ExitCode;
using pdsgen::test::read_file;
using pdsgen::test::run_cli;
using pdsgen::test::TempDir;
using pdsgen::test::write_file;

namespace {

std::vector<float> pixels(const std::string& path) {
  auto in = OIIO::ImageInput::open(path);
  REQUIRE(in);
  const OIIO::ImageSpec& spec = in->spec();
  std::vector<float> values(static_cast<std::size_t>(spec.width) * spec.height * spec.nchannels);
  REQUIRE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, values.data()));
  return values;
}

}  // namespace

TEST_CASE("input: round trip: each point-list format rasterizes like the sampled set") {
  TempDir dir;
  for (const std::string dims : {"96x64", "20x16x12"}) {
    const bool volume = dims.size() > 5;
    const std::vector<std::string> pattern{"--tile", dims, "--radius", "3", "--seed", "4"};
    for (const std::string mask : {"dots", "distance", "cells"}) {
      std::vector<std::string> sampled = pattern;
      sampled.insert(sampled.end(), {"--mask", mask, "--type", "float", "-o", dir / "s.exr"});
      if (volume) sampled.insert(sampled.end(), {"--layout", "atlas"});
      for (const std::string ext : {"csv", "txt", "ply", "npy"}) {
        sampled.insert(sampled.end(), {"-o", dir / ("p." + ext)});
      }
      REQUIRE(run_cli(sampled).exit == ExitCode::success);
      for (const std::string file : {"p.csv", "p.txt", "p.ply", "p.npy"}) {
        // Cell values are keyed by the exact coordinates, which float PLY rounds.
        if (mask == "cells" && file == "p.ply") continue;
        INFO(dims << " " << mask << " " << file);
        std::vector<std::string> read{"--tile", dims,      "--radius", "3",          "--seed",
                                      "4",      "--input", dir / file, "--mask",     mask,
                                      "--type", "float",   "-o",       dir / "r.exr"};
        if (volume) read.insert(read.end(), {"--layout", "atlas"});
        const auto result = run_cli(read);
        INFO(result.err);
        REQUIRE(result.exit == ExitCode::success);
        // Pixels compared, not bytes: the provenance (the command line) differs. Text and
        // .npy hold the exact doubles; float PLY rounds coordinates to 24 bits, which moves a
        // distance by at most ~1e-5 pixels (and no dot at these seeds).
        const std::vector<float> a = pixels(dir / "s.exr"), b = pixels(dir / "r.exr");
        REQUIRE(a.size() == b.size());
        std::size_t differ = 0;
        for (std::size_t i = 0; i < a.size(); ++i) {
          differ += std::abs(a[i] - b[i]) > (file == "p.ply" ? 1e-4f : 0.0f);
        }
        CHECK(differ == 0);
      }
    }
  }
}

TEST_CASE("input: reads hand-written files of every format") {
  TempDir dir;
  const std::array<double, 3> box{10, 8, 1};
  write_file(dir / "a.csv", "x,y\n1.5,2\n\n# a comment\n 9.75 , 0\n");
  write_file(dir / "a.txt", "1.5 2\n9.75\t0\n");
  write_file(dir / "a.ply",
             "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
             "property uchar red\nend_header\n1.5 2 255\n9.75 0 0\n");
  std::string npy = "\x93NUMPY";
  npy += std::string("\x01\x00", 2);
  std::string dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 2), }";
  dict.append((64 - (10 + dict.size() + 1) % 64) % 64, ' ');
  dict += '\n';
  npy += static_cast<char>(dict.size());
  npy += '\0';
  npy += dict;
  for (double v : {1.5, 2.0, 9.75, 0.0}) {
    char bytes[8];
    std::memcpy(bytes, &v, 8);  // the test host is little-endian (x86-64, aarch64)
    npy.append(bytes, 8);
  }
  write_file(dir / "a.npy", npy);
  for (const std::string file : {"a.csv", "a.txt", "a.ply", "a.npy"}) {
    INFO(file);
    const pdsgen::PointSet points =
        pdsgen::io::read_points(dir / file, 2, box, pdsgen::Boundary::periodic);
    CHECK(points.positions == std::vector<double>{1.5, 2, 9.75, 0});
  }
}

TEST_CASE("input: errors name the file and the line, row or vertex") {
  TempDir dir;
  struct Case {
    std::string name, content, where, what;
  };
  const Case cases[] = {
      {"nan.csv", "x,y\n1,2\nnan,3\n", ":3:", "not finite"},
      {"out.csv", "1,2\n3,9\n", ":2:", "outside the tile"},
      {"edge.txt", "0 0\n12 3\n", ":2:", "outside the tile"},
      {"negative.txt", "1 1\n2 2\n-0.5 1\n", ":3:", "outside the tile"},
      {"malformed.csv", "1,2\n3;4\n", ":2:", "not a number: '3;4'"},
      {"columns.txt", "1 2\n1 2 3\n", ":2:", "expected 2 coordinates, found 3"},
      {"empty_field.csv", "1,2\n3,\n", ":2:", "empty field"},
      {"short.ply",
       "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\n"
       "property float y\nend_header\n",
       ": vertex 0", "truncated: the file ends before the 3 vertices"},
      {"noz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n",
       ":5:", "no 'y' vertex property"},
      {"text.npy", "hello", ": header", "not a .npy file"},
      {"3d.txt", "1 2 3\n", ":1:", "the file holds 3D points, the tile is 2D"},
      {"3d.ply",
       "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
       "property float z\nend_header\n1 1 0\n",
       ":7:", "the file holds 3D points, the tile is 2D"},
  };
  for (const Case& c : cases) {
    write_file(dir / c.name, c.content);
    const auto result = run_cli(
        {"--tile", "12x8", "--input", dir / c.name, "--mask", "distance", "-o", dir / "x.exr"});
    INFO(c.name << ": " << result.err);
    CHECK(result.exit == ExitCode::usage);
    CHECK(result.err.find("--input") != std::string::npos);
    CHECK(result.err.find(c.name) != std::string::npos);
    CHECK(result.err.find(c.name + c.where) != std::string::npos);  // "FILE:LINE:" etc.
    CHECK(result.err.find(c.what) != std::string::npos);
    CHECK_FALSE(pdsgen::test::exists(dir / "x.exr"));
  }
  // A file that cannot be read is a runtime failure (exit 1), not bad content.
  const auto missing =
      run_cli({"--tile", "12x8", "--input", dir / "none.csv", "-o", dir / "x.exr"});
  CHECK(missing.exit == ExitCode::failure);
  CHECK(missing.err.find("none.csv") != std::string::npos);
  const auto extension =
      run_cli({"--tile", "12x8", "--input", dir / "p.json", "-o", dir / "x.exr"});
  CHECK(extension.exit == ExitCode::usage);
}

TEST_CASE("input: the provenance names the file instead of a stop rule; sub-pixel sets warn") {
  TempDir dir;
  // Normalised coordinates read into a pixel tile: one dot, and a warning that says why.
  write_file(dir / "unit.csv", "x,y\n0.25,0.5\n0.75,0.125\n");
  const auto result = run_cli({"--tile", "64", "--input", dir / "unit.csv", "-o", dir / "d.png",
                               "-o", dir / "p.json", "-o", dir / "p.ply"});
  REQUIRE(result.exit == ExitCode::success);
  CHECK(result.err ==
        "pdsgen: warning: --input: the 2 points span less than a pixel (0.5 x 0.375): every "
        "image shows them as one dot; were they written with --normalize?\n");
  const auto parameters = nlohmann::json::parse(read_file(dir / "p.json")).at("parameters");
  CHECK(parameters.at("input") == std::string(dir / "unit.csv"));
  CHECK(!parameters.contains("stop"));
  const std::string ply = read_file(dir / "p.ply");
  CHECK(ply.find("comment pdsgen:input " + std::string(dir / "unit.csv") + "\n") !=
        std::string::npos);
  CHECK(ply.find("pdsgen:stop") == std::string::npos);
  // Spread points: no warning.
  write_file(dir / "spread.csv", "x,y\n1,2\n40,50\n");
  CHECK(run_cli({"--tile", "64", "--input", dir / "spread.csv", "-o", dir / "d.png"}).err.empty());
}
