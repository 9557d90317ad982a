// Image readers for the tests, written the way an engine loads a texture: libpng, libtiff and
// OpenEXR's own API, with no transform (no alpha association, no gamma, no expansion), so a
// test sees exactly the samples stored in the file and not what OpenImageIO makes of them.
#pragma once

#include <string>
#include <vector>

namespace pdsgen::test {

struct RawImage {
  int width = 0, height = 0, channels = 0;
  int bits = 0;  // 8 or 16 for integer samples, 16 (half) or 32 for floating point
  bool floating = false;
  std::vector<std::string> names;  // EXR channel names (in the file's alphabetical order)
  // Samples interleaved, x fastest, rows top first: integers as stored, floats exactly.
  std::vector<double> samples;
  // TIFF: the ExtraSamples values (EXTRASAMPLE_*), one per channel beyond the colour ones.
  std::vector<int> extra_samples;

  double at(int x, int y, int c) const {
    return samples[(static_cast<std::size_t>(y) * width + x) * channels + c];
  }
  // Channel c, x fastest.
  std::vector<double> channel(int c) const;
};

// Each reader FAILs (Catch2) when the file cannot be read.
RawImage read_png_raw(const std::string& path);
RawImage read_tiff_raw(const std::string& path);
// EXR channels in the order Y, or R G B A (those present), as pdsgen writes them.
RawImage read_exr_raw(const std::string& path);
// By extension: .png, .tif/.tiff or .exr.
RawImage read_raw(const std::string& path);

}  // namespace pdsgen::test
