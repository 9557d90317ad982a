// The fuzz targets (targets.h). Besides the contract (return or pdsgen::Error), each checks
// cheap invariants of what it got back; a violation prints what broke and aborts, which
// libFuzzer and the regression runner both report with the input.
#include "targets.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "cli.h"
#include "images.h"
#include "options.h"
#include "pdsgen/error.h"
#include "pdsgen/io/read_points.h"

namespace pdsgen::fuzz {
namespace {

#define PDSGEN_FUZZ_CHECK(condition)                                                         \
  do {                                                                                       \
    if (!(condition)) {                                                                      \
      std::fprintf(stderr, "%s:%d: invariant broken: %s\n", __FILE__, __LINE__, #condition); \
      std::abort();                                                                          \
    }                                                                                        \
  } while (false)

std::string_view bytes(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The tile parse_points checks against: points of the seeds (pdsgen outputs of small tiles and
// values such as 0.5 or 1e3) fall inside it, others outside.
constexpr std::array<double, 3> kTile = {1024.0, 1024.0, 1024.0};

// Both entry points on the same bytes, and their agreement: parse_points accepts exactly the
// files whose points parse_point_file reads as finite and inside the tile, with the same values.
void points(const std::string& name, std::string_view data) {
  io::PointFile file;
  try {
    file = io::parse_point_file(name, data);
  } catch (const Error&) {
    // The same content must be refused by parse_points too (dimension 2 and 3 both).
    for (const int dimension : {2, 3}) {
      try {
        io::parse_points(name, data, dimension, kTile, Boundary::periodic);
        PDSGEN_FUZZ_CHECK(!"parse_points accepted what parse_point_file refused");
      } catch (const Error&) {
      }
    }
    return;
  }
  PDSGEN_FUZZ_CHECK(file.dimension == 2 || file.dimension == 3);
  PDSGEN_FUZZ_CHECK(file.positions.size() % file.dimension == 0);
  PDSGEN_FUZZ_CHECK(file.size() * file.dimension == file.positions.size());
  bool inside = true;
  for (std::size_t i = 0; i < file.positions.size(); ++i) {
    const double v = file.positions[i];
    inside = inside && std::isfinite(v) && v >= 0 && v < kTile[i % file.dimension];
  }
  try {
    const PointSet set = io::parse_points(name, data, file.dimension, kTile, Boundary::periodic);
    PDSGEN_FUZZ_CHECK(inside);
    PDSGEN_FUZZ_CHECK(set.dimension == file.dimension);
    PDSGEN_FUZZ_CHECK(set.positions == file.positions);
    PDSGEN_FUZZ_CHECK(set.times.size() == set.size());
  } catch (const Error& e) {
    PDSGEN_FUZZ_CHECK(!inside);
    PDSGEN_FUZZ_CHECK(e.code() == ErrorCode::invalid_argument);
  }
}

// Splits at NUL and newline bytes; a final separator gives no empty argument.
std::vector<std::string> split_arguments(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args;
  std::string current;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == 0 || data[i] == '\n') {
      args.push_back(current);
      current.clear();
    } else {
      current += static_cast<char>(data[i]);
    }
  }
  if (!current.empty()) args.push_back(current);
  return args;
}

std::filesystem::path scratch_dir() {
  std::error_code error;
  if (std::filesystem::is_directory("/dev/shm", error)) return "/dev/shm";
  return std::filesystem::temp_directory_path();
}

}  // namespace

void point_text(const std::uint8_t* data, std::size_t size) {
  points("fuzz.csv", bytes(data, size));
  points("fuzz.txt", bytes(data, size));
}

void point_ply(const std::uint8_t* data, std::size_t size) {
  points("fuzz.ply", bytes(data, size));
}

void point_npy(const std::uint8_t* data, std::size_t size) {
  points("fuzz.npy", bytes(data, size));
}

void mask_image(const std::uint8_t* data, std::size_t size) {
  // Only the reader the extension names (PNG, EXR, TIFF: what pdsanalyze documents). By default
  // OpenImageIO tries every reader it has on a file that its own one refuses, LibRaw and a
  // dozen others among them: that is third-party code that read_mask cannot guard, and it
  // makes each corrupt input ten times slower. One thread: OpenImageIO's pool adds nothing
  // for images this small.
  static const bool configured =
      OIIO::attribute("try_all_readers", 0) && OIIO::attribute("threads", 1);
  (void)configured;
  if (size == 0) return;
  const unsigned selector = data[0];
  const char* const extensions[] = {".png", ".exr", ".tif"};
  const std::string extension = extensions[selector % 3];
  const int atlas_depth = static_cast<int>(selector / 3 % 5);
  const bool slices = selector / 15 % 2 == 1;
  // One file per process, so that fuzzers running side by side do not share it.
  const std::string stem = (scratch_dir() / ("pdsgen_fuzz_" + std::to_string(getpid()))).string();
  const std::string file = stem + (slices ? "_000" : "") + extension;
  {
    std::ofstream out(file, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data) + 1, static_cast<std::streamsize>(size - 1));
    if (!out) std::abort();  // the scratch directory is full: not a finding
  }
  // A lower cap than pdsanalyze's, so that a large declared image is refused within the
  // fuzzer's memory limit; the check is the same.
  constexpr std::uint64_t kMaxPixels = std::uint64_t{1} << 22;
  try {
    const analyze::Mask mask =
        analyze::read_mask(slices ? stem + "_%03d" + extension : file, atlas_depth, kMaxPixels);
    const std::size_t pixels = mask.size[0] * mask.size[1] * mask.size[2];
    PDSGEN_FUZZ_CHECK(pixels > 0 && pixels <= kMaxPixels);
    PDSGEN_FUZZ_CHECK(mask.values.size() == pixels);
    PDSGEN_FUZZ_CHECK(atlas_depth == 0 || mask.size[2] == static_cast<std::size_t>(atlas_depth));
    PDSGEN_FUZZ_CHECK(mask.levels == 256 || mask.levels == 65536 || mask.levels == 0);
  } catch (const Error&) {
  }
  std::remove(file.c_str());
}

void pdsgen_args(const std::uint8_t* data, std::size_t size) {
  std::ostringstream out, err;
  const cli::ParseOutcome outcome = cli::parse_options(split_arguments(data, size), out, err);
  if (outcome.options) {
    PDSGEN_FUZZ_CHECK(outcome.options->channels >= 1 && outcome.options->channels <= 4);
  } else {
    // A usage error says why on err; --help and --version print on out.
    PDSGEN_FUZZ_CHECK(outcome.exit == cli::ExitCode::success ? !out.str().empty()
                                                             : !err.str().empty());
  }
}

void pdsanalyze_args(const std::uint8_t* data, std::size_t size) {
  std::vector<std::string> args = split_arguments(data, size);
  args.insert(args.begin(), "pdsanalyze");
  std::vector<const char*> argv;
  for (const std::string& arg : args) argv.push_back(arg.c_str());
  argv.push_back(nullptr);
  analyze::Options options;
  std::ostringstream out, err;
  const std::optional<analyze::ExitCode> code =
      analyze::parse_command_line(static_cast<int>(args.size()), argv.data(), options, out, err);
  if (!code) {
    PDSGEN_FUZZ_CHECK(!options.input.empty() || args.size() > 1);
    PDSGEN_FUZZ_CHECK(!options.masks.levels.empty());
  } else if (*code == analyze::ExitCode::usage) {
    PDSGEN_FUZZ_CHECK(!err.str().empty());
  }
}

Target find_target(const std::string& name) {
  if (name == "point_text") return point_text;
  if (name == "point_ply") return point_ply;
  if (name == "point_npy") return point_npy;
  if (name == "mask_image") return mask_image;
  if (name == "pdsgen_args") return pdsgen_args;
  if (name == "pdsanalyze_args") return pdsanalyze_args;
  return nullptr;
}

}  // namespace pdsgen::fuzz
