// Engine-style image readers (raw_images.h).
#include "raw_images.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <png.h>
#include <tiffio.h>

#include <catch2/catch.hpp>
#include <cstdio>
#include <cstring>
#include <memory>

namespace pdsgen::test {

std::vector<double> RawImage::channel(int c) const {
  std::vector<double> out(static_cast<std::size_t>(width) * height);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = samples[i * channels + c];
  return out;
}

namespace {

// libpng reports errors by longjmp: nothing with a destructor may live between the setjmp and
// the calls that can jump, so the buffers are filled through a plain struct set up before.
struct PngRead {
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::FILE* file = nullptr;
  png_uint_32 width = 0, height = 0;
  int bit_depth = 0, color_type = 0, channels = 0;
  std::vector<png_byte> bytes;
  std::vector<png_bytep> rows;
};

bool png_decode(PngRead& r) {
  if (setjmp(png_jmpbuf(r.png))) return false;
  png_init_io(r.png, r.file);
  png_read_info(r.png, r.info);
  int interlace = 0;
  png_get_IHDR(r.png, r.info, &r.width, &r.height, &r.bit_depth, &r.color_type, &interlace, nullptr,
               nullptr);
  r.channels = png_get_channels(r.png, r.info);
  const std::size_t row_bytes = png_get_rowbytes(r.png, r.info);
  r.bytes.resize(row_bytes * r.height);
  r.rows.resize(r.height);
  for (png_uint_32 y = 0; y < r.height; ++y) r.rows[y] = r.bytes.data() + y * row_bytes;
  png_read_image(r.png, r.rows.data());
  png_read_end(r.png, nullptr);
  return true;
}

}  // namespace

RawImage read_png_raw(const std::string& path) {
  PngRead r;
  r.file = std::fopen(path.c_str(), "rb");
  INFO(path);
  REQUIRE(r.file);
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  r.info = png_create_info_struct(r.png);
  const bool ok = r.png && r.info && png_decode(r);
  png_destroy_read_struct(&r.png, &r.info, nullptr);
  std::fclose(r.file);
  REQUIRE(ok);
  // Only the colour types pdsgen writes: grey, grey + alpha, RGB, RGBA, no palette.
  REQUIRE((r.color_type & PNG_COLOR_MASK_PALETTE) == 0);
  REQUIRE((r.bit_depth == 8 || r.bit_depth == 16));
  RawImage image;
  image.width = static_cast<int>(r.width);
  image.height = static_cast<int>(r.height);
  image.channels = r.channels;
  image.bits = r.bit_depth;
  const std::size_t n = static_cast<std::size_t>(r.width) * r.height * r.channels;
  image.samples.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    // PNG stores 16-bit samples big-endian.
    image.samples[i] = r.bit_depth == 8 ? r.bytes[i] : r.bytes[2 * i] * 256.0 + r.bytes[2 * i + 1];
  }
  return image;
}

RawImage read_tiff_raw(const std::string& path) {
  INFO(path);
  TIFFSetWarningHandler(nullptr);
  std::unique_ptr<TIFF, void (*)(TIFF*)> tif(TIFFOpen(path.c_str(), "r"), TIFFClose);
  REQUIRE(tif);
  std::uint32_t width = 0, height = 0;
  std::uint16_t spp = 1, bits = 0, format = SAMPLEFORMAT_UINT, planar = PLANARCONFIG_CONTIG;
  REQUIRE(TIFFGetField(tif.get(), TIFFTAG_IMAGEWIDTH, &width));
  REQUIRE(TIFFGetField(tif.get(), TIFFTAG_IMAGELENGTH, &height));
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLESPERPIXEL, &spp);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_BITSPERSAMPLE, &bits);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_SAMPLEFORMAT, &format);
  TIFFGetFieldDefaulted(tif.get(), TIFFTAG_PLANARCONFIG, &planar);
  RawImage image;
  std::uint16_t extra_count = 0;
  std::uint16_t* extra = nullptr;
  if (TIFFGetField(tif.get(), TIFFTAG_EXTRASAMPLES, &extra_count, &extra)) {
    image.extra_samples.assign(extra, extra + extra_count);
  }
  REQUIRE(!TIFFIsTiled(tif.get()));
  REQUIRE(planar == PLANARCONFIG_CONTIG);
  const bool floating = format == SAMPLEFORMAT_IEEEFP;
  REQUIRE(((format == SAMPLEFORMAT_UINT && (bits == 8 || bits == 16)) || (floating && bits == 32)));
  image.width = static_cast<int>(width);
  image.height = static_cast<int>(height);
  image.channels = spp;
  image.bits = bits;
  image.floating = floating;
  const std::size_t per_row = static_cast<std::size_t>(width) * spp;
  std::vector<unsigned char> row(static_cast<std::size_t>(TIFFScanlineSize(tif.get())));
  REQUIRE(row.size() >= per_row * bits / 8);
  image.samples.resize(per_row * height);
  for (std::uint32_t y = 0; y < height; ++y) {
    REQUIRE(TIFFReadScanline(tif.get(), row.data(), y, 0) == 1);
    for (std::size_t i = 0; i < per_row; ++i) {
      double v = 0;
      if (bits == 8) {
        v = row[i];
      } else if (bits == 16) {
        std::uint16_t s;  // libtiff has swapped to native byte order
        std::memcpy(&s, row.data() + 2 * i, 2);
        v = s;
      } else {
        float f;
        std::memcpy(&f, row.data() + 4 * i, 4);
        v = f;
      }
      image.samples[y * per_row + i] = v;
    }
  }
  return image;
}

RawImage read_exr_raw(const std::string& path) {
  INFO(path);
  RawImage image;
  try {
    Imf::InputFile file(path.c_str());
    const Imath::Box2i window = file.header().dataWindow();
    image.width = window.max.x - window.min.x + 1;
    image.height = window.max.y - window.min.y + 1;
    const Imf::ChannelList& list = file.header().channels();
    for (const char* name : {"Y", "R", "G", "B", "A"}) {
      if (list.findChannel(name)) image.names.push_back(name);
    }
    std::size_t in_file = 0;
    for (auto it = list.begin(); it != list.end(); ++it) ++in_file;
    REQUIRE(in_file == image.names.size());
    image.channels = static_cast<int>(image.names.size());
    REQUIRE(image.channels > 0);
    image.floating = true;
    image.bits = list.findChannel(image.names[0].c_str())->type == Imf::HALF ? 16 : 32;
    // Each channel into its own float plane: half to float is exact.
    const std::size_t n = static_cast<std::size_t>(image.width) * image.height;
    std::vector<std::vector<float>> planes(image.channels, std::vector<float>(n));
    Imf::FrameBuffer frame;
    for (int c = 0; c < image.channels; ++c) {
      REQUIRE((list.findChannel(image.names[c].c_str())->type == Imf::HALF ? 16 : 32) ==
              image.bits);
      // The data window's origin maps to planes[c][0].
      char* base = reinterpret_cast<char*>(planes[c].data()) -
                   (static_cast<std::ptrdiff_t>(window.min.y) * image.width + window.min.x) *
                       static_cast<std::ptrdiff_t>(sizeof(float));
      frame.insert(image.names[c].c_str(),
                   Imf::Slice(Imf::FLOAT, base, sizeof(float), sizeof(float) * image.width));
    }
    file.setFrameBuffer(frame);
    file.readPixels(window.min.y, window.max.y);
    image.samples.resize(n * image.channels);
    for (std::size_t i = 0; i < n; ++i) {
      for (int c = 0; c < image.channels; ++c) image.samples[i * image.channels + c] = planes[c][i];
    }
  } catch (const std::exception& e) {
    FAIL(e.what());
  }
  return image;
}

RawImage read_raw(const std::string& path) {
  auto ends_with = [&](const std::string& tail) {
    return path.size() >= tail.size() &&
           path.compare(path.size() - tail.size(), tail.size(), tail) == 0;
  };
  if (ends_with(".png")) return read_png_raw(path);
  if (ends_with(".exr")) return read_exr_raw(path);
  return read_tiff_raw(path);
}

}  // namespace pdsgen::test
