// The fuzz targets, one function per reader of user data: point lists (text, PLY,
// .npy), mask images, and the two command lines. Each takes arbitrary bytes and checks the
// contract every reader promises: it returns, or throws pdsgen::Error (caught here). Any other
// exception escapes to the caller, and a broken invariant aborts. Shared by the libFuzzer
// entry points (fuzz_main.cpp, clang builds with PDSGEN_FUZZ) and by the regression runner
// (regressions.cpp, every build), which replays the files of data/fuzz/.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace pdsgen::fuzz {

using Target = void (*)(const std::uint8_t* data, std::size_t size);

// csv and txt: the bytes are parsed as both.
void point_text(const std::uint8_t* data, std::size_t size);
void point_ply(const std::uint8_t* data, std::size_t size);
void point_npy(const std::uint8_t* data, std::size_t size);
// The first byte picks how the rest is read: b % 3 the extension (.png .exr .tif), (b / 3) % 5
// an atlas depth (0: none), (b / 15) % 2 a slice pattern ('f_%03d.ext' with one slice). The
// image goes to a file under /dev/shm (or $TMPDIR when /dev/shm is missing).
void mask_image(const std::uint8_t* data, std::size_t size);
// Arguments separated by NUL or newline bytes; parsed only, never run.
void pdsgen_args(const std::uint8_t* data, std::size_t size);
void pdsanalyze_args(const std::uint8_t* data, std::size_t size);

// The target named `name` (the part after "fuzz_"), or nullptr.
Target find_target(const std::string& name);

}  // namespace pdsgen::fuzz
