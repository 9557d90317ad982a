// Replays files through a fuzz target (targets.h), in every build: the seed corpora of
// data/fuzz/<target>/ and the inputs of crashes found and fixed, data/fuzz/regressions/<target>/.
//   pdsgen_fuzz_regressions TARGET DIR...
// Prints one line per file that breaks the contract (an exception other than pdsgen::Error, or a
// peak of memory over kMaxPeakMiB: a refused input must not have been allocated first) and exits
// 1 if any did; a crash or a broken invariant ends the process, naming the file last printed on
// stderr. Exits 1 too when the directories hold no file, so that a corpus lost in a
// move does not pass silently.
#include <sys/resource.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

#include "targets.h"

namespace {

// Far above what the inputs need (the mask target caps images at 2^22 pixels), far below the
// gigabytes a decoder trusting a corrupt header allocates and fills.
constexpr long kMaxPeakMiB = 1024;

long peak_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss / 1024;  // KiB on Linux
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: pdsgen_fuzz_regressions TARGET DIR...\n";
    return 2;
  }
  const pdsgen::fuzz::Target target = pdsgen::fuzz::find_target(argv[1]);
  if (!target) {
    std::cerr << "pdsgen_fuzz_regressions: unknown target '" << argv[1] << "'\n";
    return 2;
  }
  std::vector<std::filesystem::path> files;
  for (int i = 2; i < argc; ++i) {
    if (!std::filesystem::is_directory(argv[i])) continue;  // no regression yet for this target
    for (const auto& entry : std::filesystem::directory_iterator(argv[i])) {
      if (entry.is_regular_file()) files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  int failures = 0;
  for (const auto& file : files) {
    std::ifstream in(file, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                  std::istreambuf_iterator<char>());
    std::cerr << "replaying " << file.string() << "\n";
    try {
      target(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
    } catch (const std::exception& e) {
      std::cout << file.string() << ": unexpected exception: " << e.what() << "\n";
      ++failures;
    } catch (...) {
      std::cout << file.string() << ": unexpected exception of an unknown type\n";
      ++failures;
    }
    if (const long peak = peak_mib(); peak > kMaxPeakMiB) {
      std::cout << file.string() << ": the peak memory reached " << peak << " MiB (at most "
                << kMaxPeakMiB << ")\n";
      ++failures;
      break;  // the peak stays: later files cannot be judged
    }
  }
  std::cout << argv[1] << ": " << files.size() << " files replayed, " << failures
            << " broke the contract\n";
  return failures > 0 || files.empty() ? 1 : 0;
}
