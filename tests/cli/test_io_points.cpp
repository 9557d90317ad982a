// Point-list formats: each file is parsed here (not with pdsgen's code) and compared with the
// sampler's own points; metadata present; the same command gives the same bytes.
#include <algorithm>
#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "harness.h"
#include "pdsgen/io/read_points.h"
#include "pdsgen/version.h"

using pdsgen::test::read_file;
using pdsgen::test::run_cli;
using pdsgen::test::sample_for;
using pdsgen::test::TempDir;

namespace {

// A 2D and a 3D pattern, small enough for a fast test, non-square so that axes cannot swap.
const std::vector<std::vector<std::string>> kPatterns{
    {"--tile", "40x27.5", "--radius", "2", "--seed", "11"},
    {"--tile", "12x10x9", "--radius", "2", "--seed", "12"},
};

std::vector<std::string> with(std::vector<std::string> args, const std::vector<std::string>& more) {
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

std::vector<double> expected_values(const pdsgen::PointSet& points, bool normalize) {
  std::vector<double> values = points.positions;
  if (normalize) {
    for (std::size_t i = 0; i < values.size(); ++i)
      values[i] /= points.extent[i % points.dimension];
  }
  return values;
}

std::vector<double> parse_text(const std::string& text, char separator, int dimension,
                               bool header) {
  std::vector<std::string> lines = pdsgen::test::lines_of(text);
  if (header) {
    REQUIRE(!lines.empty());
    CHECK(lines.front() == (dimension == 2 ? "x,y" : "x,y,z"));
    lines.erase(lines.begin());
  }
  std::vector<double> values;
  for (const std::string& line : lines) {
    std::size_t start = 0;
    int fields = 0;
    while (true) {
      const std::size_t end = line.find(separator, start);
      values.push_back(pdsgen::test::parse_double(line.substr(start, end - start)));
      ++fields;
      if (end == std::string::npos) break;
      start = end + 1;
    }
    CHECK(fields == dimension);
  }
  return values;
}

// The numbers of the "points" array of pdsgen's JSON, parsed as JSON (strictly: a file that is
// not JSON or not UTF-8 fails), each point an array of `dimension` numbers.
std::vector<double> parse_json_points(const std::string& text, int dimension) {
  const auto json = nlohmann::json::parse(text);
  std::vector<double> values;
  for (const auto& point : json.at("points")) {
    CHECK(point.size() == static_cast<std::size_t>(dimension));
    for (const auto& x : point) values.push_back(x.get<double>());
  }
  CHECK(json.at("count") == json.at("points").size());
  return values;
}

template <typename T>
T little_endian(const std::string& bytes, std::size_t offset) {
  REQUIRE(offset + sizeof(T) <= bytes.size());
  std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t> bits = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) {
    bits |= static_cast<decltype(bits)>(static_cast<unsigned char>(bytes[offset + i])) << (8 * i);
  }
  T value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

struct Ply {
  std::vector<std::string> header;
  std::vector<double> values;
};

Ply parse_ply(const std::string& bytes, std::size_t count, int dimension, bool doubles) {
  const std::size_t end = bytes.find("end_header\n");
  REQUIRE(end != std::string::npos);
  Ply ply;
  ply.header = pdsgen::test::lines_of(bytes.substr(0, end));
  REQUIRE(ply.header.size() >= 3);
  CHECK(ply.header[0] == "ply");
  CHECK(ply.header[1] == "format binary_little_endian 1.0");
  std::vector<std::string> properties;
  for (const std::string& line : ply.header) {
    if (line.rfind("element vertex ", 0) == 0) CHECK(std::stoul(line.substr(15)) == count);
    if (line.rfind("property ", 0) == 0) properties.push_back(line);
  }
  const char* axes[] = {"x", "y", "z"};
  REQUIRE(properties.size() == static_cast<std::size_t>(dimension));
  for (int axis = 0; axis < dimension; ++axis) {
    CHECK(properties[axis] ==
          std::string("property ") + (doubles ? "double " : "float ") + axes[axis]);
  }
  const std::size_t data = end + 11;
  const std::size_t size = doubles ? 8 : 4;
  CHECK(bytes.size() == data + count * dimension * size);
  for (std::size_t i = 0; i < count * dimension; ++i) {
    ply.values.push_back(doubles ? little_endian<double>(bytes, data + 8 * i)
                                 : little_endian<float>(bytes, data + 4 * i));
  }
  return ply;
}

std::vector<double> parse_npy(const std::string& bytes, std::size_t count, int dimension) {
  REQUIRE(bytes.size() >= 10);
  CHECK(bytes.substr(0, 6) == "\x93NUMPY");
  CHECK(bytes[6] == 1);
  CHECK(bytes[7] == 0);
  const std::size_t header_size =
      static_cast<unsigned char>(bytes[8]) | static_cast<unsigned char>(bytes[9]) << 8;
  const std::size_t data = 10 + header_size;
  CHECK(data % 64 == 0);
  const std::string header = bytes.substr(10, header_size);
  CHECK(header.back() == '\n');
  CHECK(header.find("'descr': '<f8'") != std::string::npos);
  CHECK(header.find("'fortran_order': False") != std::string::npos);
  CHECK(header.find("'shape': (" + std::to_string(count) + ", " + std::to_string(dimension) +
                    ")") != std::string::npos);
  CHECK(bytes.size() == data + 8 * count * dimension);
  std::vector<double> values;
  for (std::size_t i = 0; i < count * dimension; ++i) {
    values.push_back(little_endian<double>(bytes, data + 8 * i));
  }
  return values;
}

void check_provenance_text(const std::string& text, const std::vector<std::string>& args) {
  CHECK(text.find("pdsgen " PDSGEN_VERSION_STRING) != std::string::npos);
  CHECK(text.find(args[1]) != std::string::npos);              // the tile
  CHECK(text.find("--seed " + args[5]) != std::string::npos);  // inside the command line
}

}  // namespace

TEST_CASE("point lists read back to the sampler's exact doubles") {
  for (const auto& pattern : kPatterns) {
    for (const bool normalize : {false, true}) {
      TempDir dir;
      std::vector<std::string> outputs{"-o", dir / "p.csv",  "-o", dir / "p.txt",
                                       "-o", dir / "p.json", "-o", dir / "p.ply",
                                       "-o", dir / "p.npy"};
      if (normalize) outputs.push_back("--normalize");
      const auto args = with(pattern, outputs);
      const auto result = run_cli(args);
      INFO("pattern " << pattern[1] << (normalize ? " normalized" : ""));
      REQUIRE(result.exit == pdsgen::cli::ExitCode::success);
      const pdsgen::PointSet points = sample_for(pattern);
      const int d = points.dimension;
      REQUIRE(points.size() > 10);
      const std::vector<double> expected = expected_values(points, normalize);

      CHECK(parse_text(read_file(dir / "p.csv"), ',', d, true) == expected);
      CHECK(parse_text(read_file(dir / "p.txt"), ' ', d, false) == expected);
      const std::string json = read_file(dir / "p.json");
      CHECK(parse_json_points(json, d) == expected);
      CHECK(parse_npy(read_file(dir / "p.npy"), points.size(), d) == expected);

      const Ply ply = parse_ply(read_file(dir / "p.ply"), points.size(), d, false);
      REQUIRE(ply.values.size() == expected.size());
      for (std::size_t i = 0; i < expected.size(); ++i) {
        CHECK(ply.values[i] == static_cast<double>(static_cast<float>(expected[i])));
      }
      // --type double applies to every .ply of a run.
      const auto doubles = run_cli(with(args, {"--type", "double", "-o", dir / "q.ply"}));
      REQUIRE(doubles.exit == pdsgen::cli::ExitCode::success);
      CHECK(parse_ply(read_file(dir / "q.ply"), points.size(), d, true).values == expected);
    }
  }
}

TEST_CASE("point lists carry the provenance where the format allows it") {
  const auto& pattern = kPatterns[0];
  TempDir dir;
  REQUIRE(run_cli(with(pattern, {"-o", dir / "p.json", "-o", dir / "p.ply"})).exit ==
          pdsgen::cli::ExitCode::success);
  const std::string text = read_file(dir / "p.json");
  check_provenance_text(text, pattern);
  CHECK(text.find("DateTime") == std::string::npos);
  const auto json = nlohmann::ordered_json::parse(text);
  std::vector<std::string> keys;
  for (const auto& item : json.items()) keys.push_back(item.key());
  CHECK(keys == std::vector<std::string>{"software", "command", "parameters", "normalized", "count",
                                         "points"});
  CHECK(json["software"] == "pdsgen " PDSGEN_VERSION_STRING);
  CHECK(json["parameters"] == nlohmann::ordered_json::parse(
                                  R"({"dimension": 2, "tile": [40, 27.5], "radius": 2, "seed": 11,
                                      "boundary": "periodic", "stop": "saturation"})"));
  CHECK(json["normalized"] == false);
  CHECK(json["command"].get<std::string>().rfind("pdsgen --tile 40x27.5 --radius 2 --seed 11 -o ",
                                                 0) == 0);

  const std::string ply = read_file(dir / "p.ply");
  const std::string header = ply.substr(0, ply.find("end_header"));
  check_provenance_text(header, pattern);
  for (const char* key : {"software", "seed", "radius", "tile", "command"}) {
    INFO(key);
    CHECK(header.find(std::string("\ncomment pdsgen:") + key + " ") != std::string::npos);
  }
  CHECK(header.find("comment pdsgen:seed 11\n") != std::string::npos);
  CHECK(header.find("comment pdsgen:radius 2\n") != std::string::npos);
  CHECK(header.find("comment pdsgen:tile 40x27.5\n") != std::string::npos);
}

TEST_CASE("file names that are not UTF-8 give valid JSON with U+FFFD for each bad byte") {
  TempDir dir;
  // Latin-1 "é" (0xe9) and a lone continuation byte: neither is UTF-8.
  const std::string csv = dir / "caf\xe9.csv", json_file = dir / "p\x80.json";
  const std::string csv_seen = dir / "caf\uFFFD.csv", json_seen = dir / "p\uFFFD.json";
  const auto run = run_cli({"--tile", "16", "--radius", "2", "-o", csv, "-o", json_file, "--json"});
  REQUIRE(run.exit == pdsgen::cli::ExitCode::success);
  // The files have their real names; only their JSON spelling is replaced.
  CHECK(std::filesystem::exists(csv));
  CHECK(std::filesystem::exists(json_file));
  CHECK(nlohmann::json::parse(run.out).at("files") == nlohmann::json::array({csv_seen, json_seen}));
  const auto points = nlohmann::json::parse(read_file(json_file));
  const std::string command = points.at("command");
  CHECK(command.find(json_seen) != std::string::npos);
  CHECK(command.find(csv_seen) != std::string::npos);
  CHECK(command.find('\x80') == std::string::npos);

  // --input records the file read: the same replacement there.
  const std::string again = dir / "again.json";
  REQUIRE(run_cli({"--tile", "16", "--input", csv, "-o", again}).exit ==
          pdsgen::cli::ExitCode::success);
  CHECK(nlohmann::json::parse(read_file(again)).at("parameters").at("input") == csv_seen);
}

TEST_CASE("the same command gives the same bytes in every format") {
  const std::vector<std::string> names{"p.csv", "p.txt", "p.json", "p.ply", "p.npy",
                                       "m.exr", "m.png", "m.tif",  "m.tiff"};
  TempDir dir;
  std::vector<std::string> args{"--tile", "48x32", "--radius", "3", "--seed", "5"};
  for (const std::string& name : names) {
    args.push_back("-o");
    args.push_back(dir / name);
  }
  REQUIRE(run_cli(args).exit == pdsgen::cli::ExitCode::success);
  std::vector<std::string> first;
  for (const std::string& name : names) first.push_back(read_file(dir / name));
  REQUIRE(run_cli(args).exit == pdsgen::cli::ExitCode::success);
  for (std::size_t i = 0; i < names.size(); ++i) {
    INFO(names[i]);
    CHECK(!first[i].empty());
    CHECK(read_file(dir / names[i]) == first[i]);
  }
  // Another seed changes the content (so the comparison above can fail).
  args[5] = "6";
  REQUIRE(run_cli(args).exit == pdsgen::cli::ExitCode::success);
  CHECK(read_file(dir / "p.csv") != first[0]);
}

namespace {

// Pairs closer than `radius` on the torus [0, side)^2, by a sweep along x over the points as
// read back from the file (an independent count: sorted, with copies shifted across the seam).
std::size_t close_pairs(std::vector<double> xy, double side, double radius) {
  const std::size_t n = xy.size() / 2;
  std::vector<std::array<double, 3>> sweep;  // x, y, index
  for (std::size_t i = 0; i < n; ++i) {
    sweep.push_back({xy[2 * i], xy[2 * i + 1], static_cast<double>(i)});
    if (xy[2 * i] < radius)
      sweep.push_back({xy[2 * i] + side, xy[2 * i + 1], static_cast<double>(i)});
  }
  std::sort(sweep.begin(), sweep.end());
  std::size_t close = 0;
  for (std::size_t a = 0; a < sweep.size(); ++a) {
    for (std::size_t b = a + 1; b < sweep.size() && sweep[b][0] - sweep[a][0] < radius; ++b) {
      if (sweep[a][2] == sweep[b][2]) continue;
      double dy = std::abs(sweep[a][1] - sweep[b][1]);
      dy = std::min(dy, side - dy);
      const double dx = sweep[b][0] - sweep[a][0];
      close += dx * dx + dy * dy < radius * radius;
    }
  }
  return close;
}

}  // namespace

TEST_CASE("a float .ply that cannot hold the minimum distance gets a warning naming --type") {
  TempDir dir;
  // A 1400^2 tile at R = 4: floats there are 2^-13 apart, coarser than the closest pairs' gap.
  const auto result = run_cli({"--tile", "1400", "--radius", "4", "-o", dir / "f.ply"});
  REQUIRE(result.exit == pdsgen::cli::ExitCode::success);
  const pdsgen::io::PointFile file = pdsgen::io::read_point_file(dir / "f.ply");
  const std::size_t expected = close_pairs(file.positions, 1400, 4);
  INFO(result.err);
  REQUIRE(expected > 0);
  CHECK(result.err == "pdsgen: warning: '" + std::string(dir / "f.ply") +
                          "': " + std::to_string(expected) +
                          " pairs of points are closer than --radius 4 once rounded to float; "
                          "--type double keeps the exact coordinates\n");
  // Doubles keep the exact coordinates: no pair below R, no warning.
  const auto exact =
      run_cli({"--tile", "1400", "--radius", "4", "--type", "double", "-o", dir / "d.ply"});
  CHECK(exact.err.empty());
  CHECK(close_pairs(pdsgen::io::read_point_file(dir / "d.ply").positions, 1400, 4) == 0);
}

TEST_CASE("'%%' is a literal '%' in output names, and so is a '%' where no counter applies") {
  TempDir dir;
  REQUIRE(run_cli({"--tile", "32", "--radius", "2", "-o", dir / "50%.csv", "-o", dir / "a%%b.png"})
              .exit == pdsgen::cli::ExitCode::success);
  CHECK(std::filesystem::exists(std::string(dir / "50%.csv")));
  CHECK(std::filesystem::exists(std::string(dir / "a%b.png")));
  REQUIRE(run_cli({"--tile", "16x16x8", "--radius", "2", "-o", dir / "v%%_%02d.png"}).exit ==
          pdsgen::cli::ExitCode::success);
  CHECK(std::filesystem::exists(std::string(dir / "v%_00.png")));
  CHECK(std::filesystem::exists(std::string(dir / "v%_07.png")));
  // "%%" and the literal name it stands for are one file.
  CHECK(run_cli({"--tile", "32", "-o", dir / "a%%b.csv", "-o", dir / "a%b.csv"}).exit ==
        pdsgen::cli::ExitCode::usage);
}

TEST_CASE("a '%' in an output's directory is an ordinary character") {
  TempDir dir;
  // Only the file name takes a counter: "%d" and "%%" in a directory are the directory's name.
  for (const std::string sub : {"50%", "%d", "a%%b"}) {
    REQUIRE(std::filesystem::create_directory(std::string(dir / sub)));
  }
  const auto run = run_cli({"--tile", "16x16x8", "--radius", "2", "-o", dir / "50%/v_%02d.png",
                            "-o", dir / "%d/p.csv", "-o", dir / "a%%b/p.csv"});
  INFO(run.err);
  REQUIRE(run.exit == pdsgen::cli::ExitCode::success);
  CHECK(std::filesystem::exists(std::string(dir / "50%/v_00.png")));
  CHECK(std::filesystem::exists(std::string(dir / "50%/v_07.png")));
  CHECK(std::filesystem::exists(std::string(dir / "%d/p.csv")));
  CHECK(std::filesystem::exists(std::string(dir / "a%%b/p.csv")));
}
