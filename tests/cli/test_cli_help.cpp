// --help, --version and the man page: grouped help with the exit codes, and every long option
// of --help documented in man/pdsgen.1.
#include <catch2/catch.hpp>
#include <regex>
#include <set>

#include "harness.h"
#include "pdsgen/version.h"

using pdsgen::test::run_cli;

namespace {

// The man page as plain text: roff's "\-" is a hyphen, font escapes (\fB, \fI, \fR, \fP) go.
std::string man_text() {
  std::string roff = pdsgen::test::read_file(PDSGEN_MAN_PAGE);
  roff = std::regex_replace(roff, std::regex(R"(\\f[BIRP])"), "");
  roff = std::regex_replace(roff, std::regex(R"(\\-)"), "-");
  return roff;
}

}  // namespace

TEST_CASE("help lists groups with units and defaults and the exit status and exits 0") {
  const auto result = run_cli({"--help"});
  CHECK(result.exit == pdsgen::cli::ExitCode::success);
  CHECK(result.err.empty());
  const std::string& help = result.out;
  const std::size_t pattern = help.find("Pattern");
  const std::size_t output = help.find("Output:");
  const std::size_t misc = help.find("Misc:");
  REQUIRE(pattern != std::string::npos);
  REQUIRE(output != std::string::npos);
  REQUIRE(misc != std::string::npos);
  CHECK(pattern < output);
  CHECK(output < misc);
  CHECK(help.find("box units") != std::string::npos);
  CHECK(help.find("--radius R=4") != std::string::npos);
  CHECK(help.find("--tile N|WxH|WxHxD=512") != std::string::npos);
  CHECK(help.find("--seed S=1") != std::string::npos);
  CHECK(help.find(pdsgen::cli::kExitStatusHelp) != std::string::npos);
  CHECK(help == pdsgen::cli::help_text());  // also: the same text every time
}

TEST_CASE("version prints pdsgen and the version") {
  const auto result = run_cli({"--version"});
  CHECK(result.exit == pdsgen::cli::ExitCode::success);
  CHECK(result.out == "pdsgen " PDSGEN_VERSION_STRING "\n");
  CHECK(std::regex_match(result.out, std::regex("pdsgen [0-9]+\\.[0-9]+\\.[0-9]+\n")));
}

TEST_CASE("every long option in --help is documented in the man page") {
  const std::string help = pdsgen::cli::help_text();
  const std::string man = man_text();
  std::set<std::string> options;
  const std::regex long_option("--[a-z][a-z-]*");
  for (auto it = std::sregex_iterator(help.begin(), help.end(), long_option);
       it != std::sregex_iterator(); ++it) {
    options.insert(it->str());
  }
  CHECK(options.size() >= 17);
  for (const std::string& option : options) {
    INFO("option " << option);
    // A whole word: --progress must not be found inside --no-progress.
    CHECK(std::regex_search(man, std::regex("(^|[^a-z-])" + option + "([^a-z-]|$)")));
  }
}

TEST_CASE("the man page has the required sections and the exit codes") {
  const std::string man = man_text();
  for (const char* section : {"NAME", "SYNOPSIS", "DESCRIPTION", "OPTIONS", "OUTPUT FORMATS",
                              "EXIT STATUS", "EXAMPLES", "FILES", "SEE ALSO"}) {
    INFO("section " << section);
    CHECK(std::regex_search(man, std::regex(std::string("\n\\.SH \"?") + section + "\"?\n")));
  }
  const std::size_t exit_status = man.find(".SH \"EXIT STATUS\"");
  REQUIRE(exit_status != std::string::npos);
  const std::string tail = man.substr(exit_status, 600);
  for (const char* code : {"\n.B 0\n", "\n.B 1\n", "\n.B 2\n"}) {
    INFO("exit code " << code);
    CHECK(tail.find(code) != std::string::npos);
  }
}
