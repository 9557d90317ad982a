// Running pdsgen in process: the summary line, --json, --quiet and the R < sqrt(2) warning.
#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <regex>

#include "harness.h"
#include "pdsgen/version.h"

using pdsgen::test::run_cli;
using pdsgen::test::sample_for;
using pdsgen::test::TempDir;

TEST_CASE("without an output one summary line gives points and coverage and CPU seconds") {
  const std::vector<std::string> args{"--tile", "96x64", "--radius", "3", "--seed", "7"};
  const auto result = run_cli(args);
  CHECK(result.exit == pdsgen::cli::ExitCode::success);
  CHECK(result.err.empty());
  std::smatch match;
  REQUIRE(std::regex_match(
      result.out, match,
      std::regex("([0-9]+) points, coverage (0\\.[0-9]{6}), [0-9]+\\.[0-9]{3} CPU seconds\n")));
  const pdsgen::PointSet points = sample_for(args);
  CHECK(std::stoul(match[1].str()) == points.size());
  CHECK(std::stod(match[2].str()) == Approx(points.coverage()).margin(1e-6));
}

TEST_CASE("json summary is one object with the parameters and counts and files") {
  TempDir dir;
  const std::string csv = dir / "p.csv";
  const auto result =
      run_cli({"--tile", "40", "--radius", "2", "--count", "20", "-o", csv, "--json"});
  CHECK(result.exit == pdsgen::cli::ExitCode::success);
  CHECK(pdsgen::test::count_lines(result.out) == 1);
  const auto summary = nlohmann::ordered_json::parse(result.out);
  std::vector<std::string> keys;
  for (const auto& item : summary.items()) keys.push_back(item.key());
  CHECK(keys == std::vector<std::string>{"software", "parameters", "points", "coverage",
                                         "cpu_seconds", "files"});
  CHECK(summary["software"] == "pdsgen " PDSGEN_VERSION_STRING);
  CHECK(summary["parameters"] == nlohmann::ordered_json::parse(
                                     R"({"dimension": 2, "tile": [40, 40], "radius": 2, "seed": 1,
                                         "boundary": "periodic", "stop": "count", "count": 20})"));
  CHECK(summary["points"] == 20);
  CHECK(summary["coverage"].get<double>() ==
        Approx(sample_for({"--tile", "40", "--radius", "2", "--count", "20"}).coverage()));
  CHECK(summary["cpu_seconds"].get<double>() >= 0);
  CHECK(summary["files"] == nlohmann::ordered_json::array({csv}));
}

TEST_CASE("with an output nothing is printed and quiet silences the summary line") {
  TempDir dir;
  auto result = run_cli({"--tile", "40", "--radius", "2", "-o", dir / "p.txt"});
  CHECK(result.exit == pdsgen::cli::ExitCode::success);
  CHECK(result.out.empty());
  CHECK(result.err.empty());
  result = run_cli({"--tile", "40", "--radius", "2", "--quiet"});
  CHECK(result.out.empty());
  CHECK(result.err.empty());
}

TEST_CASE("images warn when R < sqrt(2) lets two points share a pixel") {
  TempDir dir;
  auto result = run_cli({"--tile", "24", "--radius", "1.2", "-o", dir / "m.png"});
  CHECK(result.exit == pdsgen::cli::ExitCode::success);
  CHECK(result.err.find("warning") != std::string::npos);
  CHECK(result.err.find("--radius") != std::string::npos);
  result = run_cli({"--tile", "24", "--radius", "1.2", "-o", dir / "m.png", "--quiet"});
  CHECK(result.err.empty());
  result = run_cli({"--tile", "24", "--radius", "1.2", "-o", dir / "p.csv"});
  CHECK(result.err.empty());
  result = run_cli({"--tile", "24", "--radius", "1.5", "-o", dir / "m.png"});
  CHECK(result.err.empty());
}

TEST_CASE("progress draws on stderr and clears its line while stdout stays clean") {
  TempDir dir;
  const auto result =
      run_cli({"--tile", "16x16x5", "--radius", "2", "-o", dir / "v%d.png", "--progress"});
  CHECK(result.exit == pdsgen::cli::ExitCode::success);
  CHECK(result.out.empty());
  CHECK(result.err.find("[") != std::string::npos);
  CHECK(result.err.find("5/5 writing") == std::string::npos);  // the bar counts files done
  CHECK(result.err.find("4/5 writing") != std::string::npos);
  CHECK(result.err.substr(result.err.size() - 4) == "\r\033[K");
}
