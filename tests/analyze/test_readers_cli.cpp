// Point-list reading as pdsanalyze uses it (pdsgen::io::read_point_file: the formats of pdsgen -o,
// errors naming file and line) and the CLI parsed in process: exit codes, usage errors, the JSON
// keys.
#include <catch2/catch.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include <unistd.h>

#include <pdsgen/error.h>
#include <pdsgen/sampler.h>

#include "cli.h"
#include "helpers/error_matcher.h"
#include "images.h"
#include "pdsgen/io/read_points.h"

using namespace pdsgen::analyze;
using pdsgen::io::PointFile;
using pdsgen::io::read_point_file;
using pdsgen_test::ErrorIs;
namespace fs = std::filesystem;

namespace {

// ctest runs each test case as its own process, several at once: a directory per process, so
// that one case's remove_all() never takes another's files.
fs::path scratch() {
  const fs::path dir =
      fs::temp_directory_path() / ("pdsanalyze_test_readers-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

void write_file(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

template <typename T>
void append(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof v);  // the test host is little-endian (x86-64, arm64)
  out.append(b, sizeof v);
}

ExitCode run_args(std::vector<std::string> args, std::string* out_text = nullptr,
                  std::string* err_text = nullptr) {
  args.insert(args.begin(), "pdsanalyze");
  std::vector<const char*> argv;
  for (const auto& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  Options o;
  ExitCode code;
  if (const auto early = parse_command_line(int(argv.size()), argv.data(), o, out, err)) {
    code = *early;
  } else {
    code = run(o, out, err);
  }
  if (out_text) *out_text = out.str();
  if (err_text) *err_text = err.str();
  return code;
}

}  // namespace

TEST_CASE("readers: csv txt ply npy in 2D and 3D", "[readers]") {
  const fs::path dir = scratch();
  write_file(dir / "a.csv", "x,y\n1.5,2\n# comment\n\n3,4.25\n");
  write_file(dir / "a.txt", "1 2 3\n4\t5 6\r\n");
  PointFile csv = read_point_file((dir / "a.csv").string());
  CHECK(csv.dimension == 2);
  CHECK(csv.positions == std::vector<double>{1.5, 2, 3, 4.25});
  PointFile txt = read_point_file((dir / "a.txt").string());
  CHECK(txt.dimension == 3);
  CHECK(txt.positions == std::vector<double>{1, 2, 3, 4, 5, 6});
  // The UTF-8 byte-order mark a spreadsheet program writes before the header or the first point.
  write_file(dir / "bom.csv", "\xef\xbb\xbfx,y\n1.5,2\n");
  write_file(dir / "bom.txt",
             "\xef\xbb\xbf"
             "1 2\n");
  CHECK(read_point_file((dir / "bom.csv").string()).positions == std::vector<double>{1.5, 2});
  CHECK(read_point_file((dir / "bom.txt").string()).positions == std::vector<double>{1, 2});

  // Binary PLY as pdsgen writes it, with its provenance comments; doubles and floats.
  for (const bool doubles : {true, false}) {
    std::string ply =
        "ply\nformat binary_little_endian 1.0\ncomment pdsgen:tile 64x32\n"
        "comment pdsgen:normalized true\nelement vertex 2\n";
    ply +=
        doubles ? "property double x\nproperty double y\n" : "property float x\nproperty float y\n";
    ply += "end_header\n";
    for (const double v : {0.25, 0.5, 0.75, 0.125}) {
      if (doubles) {
        append(ply, v);
      } else {
        append(ply, float(v));
      }
    }
    write_file(dir / "a.ply", ply);
    PointFile p = read_point_file((dir / "a.ply").string());
    CHECK(p.dimension == 2);
    CHECK(p.positions == std::vector<double>{0.25, 0.5, 0.75, 0.125});
    REQUIRE(p.tile);
    CHECK((*p.tile)[0] == 64);
    CHECK((*p.tile)[1] == 32);
    CHECK(p.normalized);
  }
  // NumPy 1.0 header as np.save writes it, padded so the data starts at a multiple of 64.
  std::string dict = "{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }";
  dict.append(64 - (10 + dict.size() + 1) % 64, ' ');
  dict += '\n';
  std::string npy = std::string("\x93NUMPY\x01\x00", 8);
  npy.push_back(char(dict.size() & 0xff));
  npy.push_back(char(dict.size() >> 8));
  npy += dict;
  for (int i = 0; i < 6; ++i) append(npy, 0.5 * i);
  write_file(dir / "a.npy", npy);
  PointFile n = read_point_file((dir / "a.npy").string());
  CHECK(n.dimension == 3);
  CHECK(n.positions == std::vector<double>{0, 0.5, 1, 1.5, 2, 2.5});
}

TEST_CASE("readers: errors name the file and the line", "[readers]") {
  const fs::path dir = scratch();
  const std::string bad = (dir / "bad.csv").string();
  write_file(bad, "x,y\n1,2\n3,oops\n");
  CHECK_THROWS_WITH(read_point_file(bad), Catch::StartsWith(bad + ":3: not a number: 'oops'"));
  write_file(bad, "x,y\n1,2\n3,4,5\n");
  CHECK_THROWS_WITH(read_point_file(bad), Catch::StartsWith(bad + ":3: expected 2 coordinates"));
  write_file(bad, "a,b\n1,2\n");
  CHECK_THROWS_WITH(read_point_file(bad), Catch::StartsWith(bad + ":1: expected the header"));
  const std::string ply = (dir / "bad.ply").string();
  write_file(ply,
             "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\n"
             "property float y\nend_header\n12345678");
  CHECK_THROWS_WITH(read_point_file(ply), Catch::StartsWith(ply + ": vertex 1: truncated"));
  write_file(ply, "ply\nformat binary_big_endian 1.0\n");
  CHECK_THROWS_WITH(read_point_file(ply), Catch::StartsWith(ply + ":2: unsupported PLY format"));
  CHECK_THROWS_WITH(read_point_file((dir / "none.csv").string()),
                    Catch::Contains("none.csv: cannot open"));
  CHECK_THROWS_WITH(read_point_file((dir / "a.xyz").string()),
                    Catch::Contains("unknown point-list extension"));
  // One error type with pdsgen --input: bad content is invalid_argument, an unreadable file io.
  CHECK_THROWS_MATCHES(read_point_file(bad), pdsgen::Error,
                       ErrorIs(pdsgen::ErrorCode::invalid_argument));
  CHECK_THROWS_MATCHES(read_point_file((dir / "none.csv").string()), pdsgen::Error,
                       ErrorIs(pdsgen::ErrorCode::io));
}

TEST_CASE("cli: exit codes and usage errors", "[cli]") {
  std::string out, err;
  CHECK(run_args({"--help"}, &out) == ExitCode::success);
  CHECK(out.find("--max-frequency") != std::string::npos);
  CHECK(out.find(kExitStatusHelp) != std::string::npos);
  CHECK(run_args({"--version"}, &out) == ExitCode::success);
  CHECK(out.rfind("pdsanalyze ", 0) == 0);
  CHECK(run_args({}, nullptr, &err) == ExitCode::usage);
  CHECK(err.find("See 'pdsanalyze --help'.") != std::string::npos);
  CHECK(run_args({"x.csv", "--spectrum", "slow"}) == ExitCode::usage);
  CHECK(run_args({"x.png", "--mask", "--tile", "4"}) == ExitCode::usage);
  CHECK(run_args({"x.png", "--mask", "--levels", "0.5,1.5"}) == ExitCode::usage);
  CHECK(run_args({"x.csv", "--radius", "-1"}) == ExitCode::usage);
  const fs::path dir = scratch();
  write_file(dir / "p.csv", "x,y\n1,1\n3,3\n");
  CHECK(run_args({(dir / "p.csv").string()}, nullptr, &err) == ExitCode::usage);  // no tile
  CHECK(err.find("--tile") != std::string::npos);
  CHECK(run_args({(dir / "p.csv").string(), "--tile", "4x4x4"}) == ExitCode::usage);
  CHECK(run_args({(dir / "missing.csv").string(), "--tile", "4"}, nullptr, &err) ==
        ExitCode::failure);
  CHECK(err.find("missing.csv") != std::string::npos);
  // A slice pattern with --depth: a usage error naming the file (it was read at the slices'
  // depth, --depth ignored; found by fuzz_mask_image).
  Mask slice;
  slice.size = {4, 4, 1};
  slice.levels = 256;
  for (int i = 0; i < 16; ++i) slice.values.push_back(i);
  write_mask((dir / "vol_000.png").string(), slice);
  CHECK(run_args({(dir / "vol_%03d.png").string(), "--mask", "--depth", "2"}, nullptr, &err) ==
        ExitCode::usage);
  CHECK(err.find("vol_%03d.png: names slices; an atlas depth (2)") != std::string::npos);
  CHECK(run_args({(dir / "vol_%03d.png").string(), "--mask"}) == ExitCode::success);
}

TEST_CASE("cli: --json prints the documented keys and --plot writes the pictures", "[cli]") {
  pdsgen::SamplerParams sp;
  sp.extent = {48, 48, 48};
  sp.radius = 2;
  const pdsgen::PointSet set = pdsgen::sample(sp);
  const fs::path dir = scratch();
  {
    std::ofstream csv(dir / "sat.csv");
    csv << "x,y\n";
    csv.precision(17);
    for (std::size_t i = 0; i < set.size(); ++i)
      csv << set.point(i)[0] << "," << set.point(i)[1] << "\n";
  }
  std::string out;
  REQUIRE(run_args({(dir / "sat.csv").string(), "--tile", "48", "--json", "--plot",
                    (dir / "plots").string()},
                   &out) == ExitCode::success);
  const auto report = nlohmann::ordered_json::parse(out);
  std::vector<std::string> keys;
  for (const auto& item : report.items()) keys.push_back(item.key());
  const std::vector<std::string> documented{"points",
                                            "radius",
                                            "min_distance",
                                            "close_pairs",
                                            "coverage",
                                            "coverage_vs_saturation",
                                            "maximal",
                                            "largest_empty_ball",
                                            "normalized_radius",
                                            "spectrum_low",
                                            "spectrum_peak",
                                            "spectrum_peak_frequency",
                                            "effective_nyquist",
                                            "oscillations",
                                            "anisotropy",
                                            "spectrum_method",
                                            "spectrum",
                                            "pair_correlation"};
  CHECK(keys == documented);
  CHECK(report["maximal"] == true);
  CHECK(report["points"] == set.size());
  CHECK(report["spectrum_method"].is_string());
  CHECK(report["pair_correlation"]["r"].size() == report["pair_correlation"]["g"].size());
  CHECK(report["spectrum"]["frequency"].size() == report["spectrum"]["power"].size());
  for (const char* name : {"periodogram.png", "radial_spectrum.svg", "pair_correlation.svg"})
    CHECK(fs::file_size(dir / "plots" / name) > 100);
  std::ifstream svg(dir / "plots" / "radial_spectrum.svg");
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  CHECK(text.find("power P(f)") != std::string::npos);  // labelled axes
  CHECK(text.find("<path d=\" M") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("cli: --mask --json and the text report carry every mask measure", "[cli]") {
  const fs::path dir = scratch();
  Mask mask;
  mask.size = {32, 24, 1};
  mask.levels = 65536;
  for (std::size_t i = 0; i < 32 * 24; ++i) mask.values.push_back(double((i * 97) % 768 * 80));
  write_mask((dir / "m.png").string(), mask);
  std::string json, text;
  REQUIRE(run_args({(dir / "m.png").string(), "--mask", "--json"}, &json) == ExitCode::success);
  REQUIRE(run_args({(dir / "m.png").string(), "--mask"}, &text) == ExitCode::success);
  const auto report = nlohmann::json::parse(json);
  std::set<std::string> top, level;
  for (const auto& item : report.items()) top.insert(item.key());
  REQUIRE(!report.at("levels").empty());
  for (const auto& entry : report.at("levels")) {
    for (const auto& item : entry.items()) level.insert(item.key());
  }
  CHECK(report["width"] == 32);
  CHECK(report["height"] == 24);
  CHECK(top == std::set<std::string>{"width", "height", "depth", "permutation", "flat",
                                     "grey_low_band", "checkerboard", "levels"});
  CHECK(level == std::set<std::string>{"level", "fraction", "LF", "LF_half", "vc_energy",
                                       "adjacent_fraction", "touching", "ring_peak",
                                       "ring_peak_frequency", "rho_p01", "seam"});
  for (const char* name : {"grey_low_band", "checkerboard", "touching", "ring_peak", "LF_half"})
    CHECK(text.find(name) != std::string::npos);
  fs::remove_all(dir);
}
