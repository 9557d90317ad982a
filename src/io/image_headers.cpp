// Header checks of PNG, TIFF and OpenEXR files (image_headers.h); OpenEXR's by its own library.
// Each rule is one the format itself imposes on a valid file (what is declared must be in the
// file), so no valid image is refused; the policy limits are the callers': the pixel cap, 16 bytes
// a pixel decoded.
#include "image_headers.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <tuple>
#include <vector>

#include <OpenEXR/openexr.h>
#include <pdsgen/describe_bytes.h>
#include <pdsgen/error.h>

namespace pdsgen::io {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw Error(ErrorCode::io, "input", path + ": " + message);
}

// A chunk type or a message quoting a file as printable text (the bytes may be anything).
std::string printable(const std::string& name) {
  std::string text = name;
  for (char& c : text)
    if (c < 0x20 || c > 0x7e) c = '?';
  return text;
}

std::uint32_t big_endian_u32(const unsigned char* b) {
  return std::uint32_t{b[0]} << 24 | std::uint32_t{b[1]} << 16 | std::uint32_t{b[2]} << 8 | b[3];
}

std::uint32_t little_endian_u32(const unsigned char* b) {
  return std::uint32_t{b[0]} | std::uint32_t{b[1]} << 8 | std::uint32_t{b[2]} << 16 |
         std::uint32_t{b[3]} << 24;
}

// PNG: an 8-byte signature, then chunks of length (4 bytes, big-endian, at most 2^31 - 1),
// type (4), data (length) and CRC (4), up to IEND. libpng allocates a chunk's declared length
// before reading it (fuzzing found a text chunk declaring 1.9 GB in a 600-byte file), so
// every chunk must fit in what is left of the file.
//
// Deflate expands at most 1032 times (a 258-byte match in two bits), so the image data (IDAT
// chunks) must be at least 1/1032 of the pixels' bytes: a 74-byte file declaring 16384 x 16384
// is refused here instead of being decoded into gigabytes of zeros.
// Kept (OpenEXR's limits cover OpenEXR, images.cpp): OpenImageIO 2.4 sets no libpng limit, and
// its limits:* attributes are read by its TIFF reader only.
void check_png(std::ifstream& in, const std::string& path, std::uint64_t file_size,
               std::uint64_t max_pixels) {
  std::uint64_t at = 8;
  double pixel_bytes = 0;  // from IHDR: width x height x channels x bit depth / 8
  std::uint64_t data_bytes = 0;
  for (unsigned char head[8];
       in.seekg(static_cast<std::streamoff>(at)) && in.read(reinterpret_cast<char*>(head), 8);) {
    const std::uint64_t length = big_endian_u32(head);
    const std::string type(reinterpret_cast<const char*>(head) + 4, 4);
    if (length > 0x7fffffffu || length + 12 > file_size - at)
      fail(path, "PNG chunk '" + printable(type) + "' declares " + std::to_string(length) +
                     " bytes, more than the file holds");
    unsigned char ihdr[13];
    if (type == "IHDR" && length == 13 && in.read(reinterpret_cast<char*>(ihdr), 13)) {
      static constexpr int kChannels[7] = {1, 0, 3, 1, 2, 0, 4};  // by colour type
      const int channels = ihdr[9] < 7 ? kChannels[ihdr[9]] : 0;
      // Over the cap is a usage problem whatever the data holds: said first.
      check_pixel_count(path, big_endian_u32(ihdr), big_endian_u32(ihdr + 4), max_pixels);
      pixel_bytes = static_cast<double>(big_endian_u32(ihdr)) * big_endian_u32(ihdr + 4) *
                    channels * ihdr[8] / 8;
    }
    if (type == "IDAT") data_bytes += length;
    if (type == "IEND") break;
    at += 12 + length;
  }
  // Also when the file ends before IEND (libpng would report that only after allocating).
  if (pixel_bytes > 1032.0 * static_cast<double>(data_bytes))
    fail(path, "PNG: " + std::to_string(data_bytes) + " bytes of image data cannot hold the " +
                   describe_bytes(pixel_bytes) + " of pixels the header declares");
}

// Classic TIFF: the strips (or tiles) of the first directory, which is what OpenImageIO reads,
// must lie inside the file. libtiff decodes a truncated file with its missing rows as zeros and
// no error, so a truncated mask would otherwise be analysed as valid. Kept: a limit on declared
// sizes does not see a file cut short.
void check_tiff(std::ifstream& in, const std::string& path, std::uint64_t file_size, bool little) {
  const auto u16 = [little](const unsigned char* b) -> std::uint32_t {
    return little ? b[0] | b[1] << 8 : b[0] << 8 | b[1];
  };
  const auto u32 = [little](const unsigned char* b) {
    return little ? little_endian_u32(b) : big_endian_u32(b);
  };
  // Bytes [at, at + n) of the file, or a failure naming `what` when they are not all there.
  const auto bytes_at = [&](std::uint64_t at, std::uint64_t n, const std::string& what) {
    if (at > file_size || n > file_size - at)
      fail(path, "TIFF: " + what + " lies beyond the end of the file (" +
                     std::to_string(file_size) + " bytes): truncated or corrupt");
    std::vector<unsigned char> out(n);
    in.clear();
    if (!in.seekg(static_cast<std::streamoff>(at)) ||
        !in.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(n)))
      fail(path, "TIFF: cannot read " + what);
    return out;
  };
  const std::uint64_t directory = u32(bytes_at(4, 4, "the header").data());
  const std::uint32_t entries = u16(bytes_at(directory, 2, "the first directory").data());
  const std::vector<unsigned char> table =
      bytes_at(directory + 2, 12 * std::uint64_t{entries}, "the first directory");
  // The values of one entry: SHORT or LONG, inline when they fit in 4 bytes.
  const auto values = [&](const unsigned char* entry, const std::string& what) {
    const std::uint32_t type = u16(entry + 2);
    const std::uint64_t count = u32(entry + 4);
    const std::uint64_t size = type == 3 ? 2 : type == 4 ? 4 : 0;
    if (size == 0) fail(path, "TIFF: " + what + " of type " + std::to_string(type));
    const std::vector<unsigned char> data = count * size <= 4
                                                ? std::vector<unsigned char>(entry + 8, entry + 12)
                                                : bytes_at(u32(entry + 8), count * size, what);
    std::vector<std::uint64_t> out(count);
    for (std::uint64_t i = 0; i < count; ++i)
      out[i] = size == 2 ? u16(data.data() + 2 * i) : u32(data.data() + 4 * i);
    return out;
  };
  std::vector<std::uint64_t> offsets, counts;
  for (std::uint32_t i = 0; i < entries; ++i) {
    const unsigned char* entry = table.data() + 12 * i;
    const std::uint32_t tag = u16(entry);
    if (tag == 273 || tag == 324) offsets = values(entry, "the strip offsets");
    if (tag == 279 || tag == 325) counts = values(entry, "the strip byte counts");
  }
  if (offsets.size() != counts.size())
    fail(path, "TIFF: " + std::to_string(offsets.size()) + " strip offsets but " +
                   std::to_string(counts.size()) + " byte counts");
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    if (offsets[i] > file_size || counts[i] > file_size - offsets[i])
      fail(path, "TIFF: strip " + std::to_string(i) + " (bytes " + std::to_string(offsets[i]) +
                     " to " + std::to_string(offsets[i] + counts[i]) +
                     ") lies beyond the end of the file (" + std::to_string(file_size) +
                     " bytes): truncated");
  }
}

// OpenEXR: its core library parses the header strictly, knowing the file's size (OpenImageIO
// 2.4 gives it none, which turns its size checks off): each attribute must have its type's
// size and layout and fit in the file, and each part's chunk offset table must fit in the file
// before it is allocated. OpenImageIO then decodes with the same library (images.cpp), so the
// header it reads is the one checked here.
class ExrHeader {
 public:
  ExrHeader(const std::string& path, std::uint64_t max_pixels)
      : path_(path), max_pixels_(max_pixels) {
    exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
    init.user_data = &first_error_;
    init.error_handler_fn = [](exr_const_context_t context, exr_result_t, const char* message) {
      void* error = nullptr;
      exr_get_user_data(context, &error);
      if (error && message && static_cast<std::string*>(error)->empty())
        *static_cast<std::string*>(error) = message;
    };
    init.flags = EXR_CONTEXT_FLAG_STRICT_HEADER;
    // A tile is decoded whole, even one larger than the image: at most `max_pixels` pixels.
    init.max_tile_width = init.max_tile_height = static_cast<int>(
        std::clamp(std::floor(std::sqrt(static_cast<double>(max_pixels))), 1.0, double{INT_MAX}));
    check(exr_start_read(&context_, path.c_str(), &init));
  }
  ~ExrHeader() { exr_finish(&context_); }
  ExrHeader(const ExrHeader&) = delete;
  ExrHeader& operator=(const ExrHeader&) = delete;

  // Fails naming the file with what OpenEXR reported first (the cause; later reports follow
  // from it) unless `result` is success. A success forgets what was reported on the way (a
  // chunkCount OpenEXR replaces by its own count).
  void check(exr_result_t result) {
    if (result == EXR_ERR_SUCCESS) {
      first_error_.clear();
      return;
    }
    fail(path_, "OpenEXR: " + printable(first_error_.empty() ? exr_get_default_error_message(result)
                                                             : first_error_));
  }

  void check_parts() {
    int parts = 0;
    check(exr_get_count(context_, &parts));
    for (int part = 0; part < parts; ++part) {
      exr_storage_t storage{};
      check(exr_get_storage(context_, part, &storage));
      if (storage == EXR_STORAGE_DEEP_SCANLINE || storage == EXR_STORAGE_DEEP_TILED)
        fail(path_, "deep OpenEXR images are not masks");
      exr_compression_t compression{};
      check(exr_get_compression(context_, part, &compression));
      if (const std::string old = without_dwa();
          !old.empty() &&
          (compression == EXR_COMPRESSION_DWAA || compression == EXR_COMPRESSION_DWAB))
        fail(path_, "OpenEXR " + old +
                        " cannot decode DWAA or DWAB compression; save the mask with " +
                        "another one (OpenEXR 3.1.8 and later decode it)");
      exr_attr_box2i_t window{};
      check(exr_get_data_window(context_, part, &window));
      // Over the cap is a usage problem whatever the data holds: said first. OpenEXR keeps the
      // window's corners within +-2^30.
      check_pixel_count(path_, std::int64_t{window.max.x} - window.min.x + 1,
                        std::int64_t{window.max.y} - window.min.y + 1, max_pixels_);
      // Reading the first chunk's place loads the offset table, checked against the file first.
      exr_chunk_info_t chunk{};
      check(storage == EXR_STORAGE_TILED
                ? exr_read_tile_chunk_info(context_, part, 0, 0, 0, 0, &chunk)
                : exr_read_scanline_chunk_info(context_, part, window.min.y, &chunk));
    }
  }

 private:
  // The core library's version when it cannot decode DWAA or DWAB (before 3.1.8, where it
  // reports every such chunk as corrupt), or "".
  static std::string without_dwa() {
    int major = 0, minor = 0, patch = 0;
    const char* extra = nullptr;
    exr_get_library_version(&major, &minor, &patch, &extra);
    if (std::tuple(major, minor, patch) >= std::tuple(3, 1, 8)) return "";
    return std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(patch);
  }

  std::string path_;
  std::uint64_t max_pixels_;
  std::string first_error_;
  exr_context_t context_ = nullptr;
};

}  // namespace

void check_pixel_count(const std::string& path, std::int64_t width, std::int64_t height,
                       std::uint64_t max_pixels) {
  // Both are below 2^32 (an OpenEXR box, OpenImageIO's ints), so the product fits in 64 bits.
  if (static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) > max_pixels)
    throw Error(ErrorCode::invalid_argument, "input",
                path + ": the image declares " + std::to_string(width) + "x" +
                    std::to_string(height) + " pixels, more than the " +
                    std::to_string(max_pixels) +
                    " an image may hold (with its other slices; at most 2^28, and what " +
                    "--max-memory allows)");
}

void check_decoded_size(const std::string& path, std::int64_t width, std::int64_t height,
                        std::uint64_t bytes_per_pixel, std::uint64_t max_pixels) {
  // In doubles: the three factors are any 64-bit values. Rounding (a relative 1e-16) does
  // not matter to a limit of policy.
  const double bytes = static_cast<double>(width) * static_cast<double>(height) *
                       static_cast<double>(bytes_per_pixel);
  const double limit = static_cast<double>(kMaxBytesPerPixel) * static_cast<double>(max_pixels);
  if (bytes > limit)
    throw Error(ErrorCode::invalid_argument, "input",
                path + ": the image declares " + std::to_string(width) + "x" +
                    std::to_string(height) + " pixels of " + std::to_string(bytes_per_pixel) +
                    " bytes (all channels), more than the " + describe_bytes(limit) +
                    " an image may take");
}

void check_image_header(const std::string& path, std::uint64_t max_pixels) {
  std::ifstream in(path, std::ios::binary);
  unsigned char head[8];
  if (!in.read(reinterpret_cast<char*>(head), 8)) return;  // the decoder says why
  std::error_code error;
  const std::uint64_t file_size = std::filesystem::file_size(path, error);
  if (error) return;
  static constexpr unsigned char kPng[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (std::memcmp(head, kPng, 8) == 0) check_png(in, path, file_size, max_pixels);
  if (head[0] == 0x76 && head[1] == 0x2f && head[2] == 0x31 && head[3] == 0x01)
    ExrHeader(path, max_pixels).check_parts();
  if (std::memcmp(head, "II*\0", 4) == 0 || std::memcmp(head, "MM\0*", 4) == 0)
    check_tiff(in, path, file_size, head[0] == 'I');
}

}  // namespace pdsgen::io
