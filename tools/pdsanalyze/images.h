// Image I/O for pdsanalyze through OpenImageIO: reading masks (PNG 8/16-bit, EXR, TIFF; 3D as
// numbered slices or an atlas, by pdsgen/io/read_image.h) and writing greyscale PNG pictures.
// OpenImageIO is in the image module (image_codec.h), loaded by the first call here: a failure
// to load it is an Error(io) naming the file, as any other failure to read or write it.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "metrics_mask.h"
#include "pdsgen/io/read_image.h"

namespace pdsgen::analyze {

// The most pixels read_mask reads (all slices together): 2^28, e.g. 16384 x 16384 or
// 512 x 512 x 1024. Reading holds about 20 bytes per pixel at the peak (5 GiB at the cap).
inline constexpr std::uint64_t kMaxMaskPixels = io::kMaxImagePixels;

// The heap a mask analysis may hold per pixel at its peak: reading, the metrics and the --plot
// pictures together (a bound above the peak measured on 1024^2 and 2048^2 masks; see the
// README). --max-memory divided by this caps the pixels read.
inline constexpr std::uint64_t kAnalysisBytesPerPixel = 64;

// The pixels a mask analysis may read within `max_memory` bytes: at most kMaxMaskPixels.
inline std::uint64_t mask_pixel_limit(std::uint64_t max_memory) {
  return max_memory / kAnalysisBytesPerPixel < kMaxMaskPixels ? max_memory / kAnalysisBytesPerPixel
                                                              : kMaxMaskPixels;
}

// Reads the first channel of an image, of numbered slices ("vol_%03d.png") or of an atlas of
// `atlas_depth` slices, as io::read_image_grid() does (its comment has the rules and errors).
// Integer images keep their exact values (Mask::levels = 2^bits).
Mask read_mask(const std::string& path, int atlas_depth = 0,
               std::uint64_t max_pixels = kMaxMaskPixels);

// Writes a 2D mask (size[2] == 1) as a one-channel image: 8 or 16 bit when mask.levels is 256
// or 65536 (values written as they are), float otherwise. For tests and tools that make masks.
void write_mask(const std::string& path, const Mask& mask);

// Writes an 8-bit greyscale PNG (or whatever the extension names), width x height, row 0 on
// top. Throws pdsgen::Error(io).
void write_grey_image(const std::string& path, int width, int height,
                      const std::vector<std::uint8_t>& pixels);

// The same picture, always PNG, into `temporary`, a file io::StagedFiles::stage() created for
// `destination` (io::write_staged_image: every byte checked).
void write_staged_grey_image(const std::string& temporary, const std::string& destination,
                             int width, int height, const std::vector<std::uint8_t>& pixels);

}  // namespace pdsgen::analyze
