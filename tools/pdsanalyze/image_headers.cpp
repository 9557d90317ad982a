// Header walks of PNG and OpenEXR files (image_headers.h). Each rule is one the format itself
// imposes on a valid file (what is declared must be in the file), so no valid mask is refused;
// the policy limits are pdsanalyze's: the pixel cap, 16 bytes a pixel decoded, no deep data.
#include "image_headers.h"

#include <algorithm>
#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <vector>

#include <pdsgen/describe_bytes.h>
#include <pdsgen/error.h>

namespace pdsgen::analyze {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw Error(ErrorCode::io, "input", path + ": " + message);
}

// A chunk type or attribute name as printable text (the bytes may be anything).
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

std::int32_t little_endian_i32(const unsigned char* b) {
  return static_cast<std::int32_t>(little_endian_u32(b));
}

// PNG: an 8-byte signature, then chunks of length (4 bytes, big-endian, at most 2^31 - 1),
// type (4), data (length) and CRC (4), up to IEND. libpng allocates a chunk's declared length
// before reading it (fuzzing found a text chunk declaring 1.9 GB in a 600-byte file), so
// every chunk must fit in what is left of the file.
//
// Deflate expands at most 1032 times (a 258-byte match in two bits), so the image data (IDAT
// chunks) must be at least 1/1032 of the pixels' bytes: a 74-byte file declaring 16384 x 16384
// is refused here instead of being decoded into gigabytes of zeros.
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

// What one OpenEXR part's header says about the size of its pixels and offset table.
struct ExrPart {
  std::optional<std::array<std::int64_t, 2>> window;  // width, height of the data window
  int compression = -1;
  std::optional<std::array<std::uint32_t, 2>> tile;  // the "tiles" attribute's tile size
  std::optional<std::int64_t> chunk_count;
  std::string type;                   // the "type" attribute (multipart files)
  std::uint64_t bytes_per_pixel = 0;  // all channels, before subsampling
};

// Scanlines per chunk of each OpenEXR compression (none, RLE, ZIPS, ZIP, PIZ, PXR24, B44,
// B44A, DWAA, DWAB); an unknown one counts as the largest, which gives the fewest chunks.
std::int64_t lines_per_chunk(int compression) {
  constexpr std::array<std::int64_t, 10> kLines = {1, 1, 1, 16, 32, 16, 32, 32, 32, 256};
  return compression >= 0 && compression < 10 ? kLines[compression] : 256;
}

// The fewest chunks a valid file with this header has: the offset table OpenEXR allocates
// holds one 64-bit offset per chunk, and it is stored uncompressed right after the headers.
std::int64_t fewest_chunks(const ExrPart& part, bool tiled) {
  const auto [width, height] = *part.window;
  std::int64_t chunks = 0;
  if (tiled && part.tile && (*part.tile)[0] > 0 && (*part.tile)[1] > 0) {
    // Level 0 alone: mipmap and ripmap levels only add chunks.
    chunks = (width + (*part.tile)[0] - 1) / (*part.tile)[0] *
             ((height + (*part.tile)[1] - 1) / (*part.tile)[1]);
  } else if (!tiled) {
    const std::int64_t lines = lines_per_chunk(part.compression);
    chunks = (height + lines - 1) / lines;
  }
  return std::max(chunks, part.chunk_count.value_or(0));
}

// The bytes OpenEXR 3.1 reads for a value of each fixed-size type it knows; 0 for the others.
int fixed_value_size(const std::string& type) {
  static const std::array<std::pair<const char*, int>, 24> kSizes = {{
      {"box2f", 16},
      {"box2i", 16},
      {"chromaticities", 32},
      {"compression", 1},
      {"deepImageState", 1},
      {"double", 8},
      {"envmap", 1},
      {"float", 4},
      {"int", 4},
      {"keycode", 28},
      {"lineOrder", 1},
      {"m33d", 72},
      {"m33f", 36},
      {"m44d", 128},
      {"m44f", 64},
      {"rational", 8},
      {"tiledesc", 9},
      {"timecode", 8},
      {"v2d", 16},
      {"v2f", 8},
      {"v2i", 8},
      {"v3d", 24},
      {"v3f", 12},
      {"v3i", 12},
  }};
  for (const auto& [name, size] : kSizes)
    if (type == name) return size;
  return 0;
}

// The bytes a pixel of a channel list takes (before subsampling), or nullopt when OpenEXR 3.1
// would not read exactly `value`: it reads channels up to an empty name, each a name\0, an
// int32 pixel type (0 uint, 1 half, 2 float) and 12 more bytes, wherever that ends.
std::optional<std::uint64_t> channel_bytes(const std::vector<unsigned char>& value) {
  const std::size_t size = value.size();
  std::uint64_t bytes = 0;
  std::size_t i = 0;
  while (i < size && value[i] != 0) {
    const auto end = std::find(value.begin() + static_cast<std::ptrdiff_t>(i), value.end(), 0);
    const auto next = static_cast<std::size_t>(end - value.begin()) + 1;
    if (end == value.end() || next - i > 256 || size - next < 16) return std::nullopt;
    bytes += little_endian_i32(&value[next]) == 1 ? 2 : 4;
    i = next + 16;  // pixel type, linear flag, 3 reserved bytes, x and y sampling
  }
  if (i + 1 != size) return std::nullopt;  // the empty name must end the attribute
  return bytes;
}

// Why OpenEXR 3.1 would not read exactly `value` for a value of a variable-size type other
// than a channel list (channel_bytes), or "" when it would: it reads a string vector while
// bytes remain (each string's length first), float vectors four bytes at a time and a preview
// as its width and height declare. Strings and unknown (opaque) types are read as declared.
std::string layout_problem(const std::string& type, const std::vector<unsigned char>& value) {
  const std::size_t size = value.size();
  if (type == "stringvector") {
    for (std::size_t i = 0; i < size;) {
      if (size - i < 4) return "a string length runs past the attribute";
      const std::int32_t length = little_endian_i32(&value[i]);
      i += 4;
      if (length < 0 || static_cast<std::size_t>(length) > size - i)
        return "a string declares " + std::to_string(length) +
               " bytes, more than the attribute holds";
      i += static_cast<std::size_t>(length);
    }
    return "";
  }
  if (type == "floatvector" && size % 4 != 0) return "not a whole number of floats";
  if (type == "preview") {
    // uint32 width and height, then 4 bytes a pixel; the product is below 2^64.
    if (size < 8 || (size - 8) % 4 != 0 ||
        std::uint64_t{little_endian_u32(&value[0])} * little_endian_u32(&value[4]) !=
            (size - 8) / 4)
      return "the preview image's size differs from the attribute's";
  }
  if (type == "idmanifest" && size < 4) return "truncated";  // the uncompressed size comes first
  return "";
}

// OpenEXR: magic, version word, then per part a list of attributes (name\0 type\0 int32 size,
// value) ended by \0; in a multipart file the list of parts ends with one more \0. Then the
// parts' offset tables. OpenEXR 3.1 trusts the declared sizes: attribute values, strings in a
// string vector, preview images, the offset table (from the data window or chunkCount) and
// line buffers (from the data window and the channel list) are allocated as declared.
void check_exr(std::ifstream& in, const std::string& path, std::uint64_t file_size,
               const unsigned char* head, std::uint64_t max_pixels) {
  const bool tiled_flag = (head[5] & 0x02) != 0;  // bit 9 of the version word
  const bool deep_flag = (head[5] & 0x08) != 0;   // bit 11
  const bool multipart = (head[5] & 0x10) != 0;   // bit 12
  auto read_name = [&](std::string& name) {
    name.clear();
    for (char c; in.get(c) && c != '\0';) {
      if (name.size() == 255) fail(path, "OpenEXR header: a name longer than 255 bytes");
      name += c;
    }
    if (!in) fail(path, "OpenEXR header: truncated");
  };
  auto read_value = [&](std::vector<unsigned char>& value, std::int32_t size) {
    value.resize(static_cast<std::size_t>(size));
    if (!in.read(reinterpret_cast<char*>(value.data()), size))
      fail(path, "OpenEXR header: truncated");
  };
  std::vector<ExrPart> parts;
  std::string name, type;
  std::vector<unsigned char> value;
  for (;;) {
    read_name(name);
    if (name.empty()) {
      if (parts.empty()) fail(path, "OpenEXR header: no attribute");
      break;  // the end of the part list (multipart)
    }
    ExrPart& part = parts.emplace_back();
    for (; !name.empty(); read_name(name)) {
      read_name(type);
      unsigned char size_bytes[4];
      if (!in.read(reinterpret_cast<char*>(size_bytes), 4)) fail(path, "OpenEXR header: truncated");
      const std::int32_t size = little_endian_i32(size_bytes);
      const auto at = static_cast<std::uint64_t>(in.tellg());
      const std::string what = "OpenEXR header: attribute '" + printable(name) + "'";
      if (size < 0 || static_cast<std::uint64_t>(size) > file_size - at)
        fail(path, what + " declares " + std::to_string(size) + " bytes, more than the file holds");
      // OpenEXR reads as many bytes as a fixed-size type has, whatever the size field says:
      // a box2i declaring 80 bytes made it read the rest as attributes of its own.
      if (const int fixed = fixed_value_size(type); fixed > 0 && size != fixed)
        fail(path, what + " of type " + type + " declares " + std::to_string(size) +
                       " bytes instead of " + std::to_string(fixed));
      const bool inspected = type == "box2i" || type == "compression" || type == "tiledesc" ||
                             type == "int" || type == "string" || type == "chlist" ||
                             type == "stringvector" || type == "floatvector" || type == "preview" ||
                             type == "idmanifest";
      if (!inspected) {
        in.seekg(size, std::ios::cur);
        continue;
      }
      // At most 2^31 - 1 bytes, and in the file: reading the value is safe.
      read_value(value, size);
      if (const std::string problem = layout_problem(type, value); !problem.empty())
        fail(path, what + ": " + problem);
      if (name == "dataWindow" && type == "box2i") {
        const std::int64_t width =
            std::int64_t{little_endian_i32(&value[8])} - little_endian_i32(&value[0]) + 1;
        const std::int64_t height =
            std::int64_t{little_endian_i32(&value[12])} - little_endian_i32(&value[4]) + 1;
        if (width <= 0 || height <= 0) fail(path, "OpenEXR header: an empty data window");
        part.window = {width, height};
        check_pixel_count(path, width, height, max_pixels);
      } else if (name == "compression" && type == "compression") {
        part.compression = value[0];
      } else if (name == "tiles" && type == "tiledesc") {
        part.tile = {little_endian_u32(&value[0]), little_endian_u32(&value[4])};
      } else if (name == "chunkCount" && type == "int") {
        const std::int32_t count = little_endian_i32(&value[0]);
        if (count < 0) fail(path, "OpenEXR header: a negative chunkCount");
        part.chunk_count = count;
      } else if (name == "type" && type == "string") {
        part.type.assign(value.begin(), value.end());
      } else if (type == "chlist") {
        const std::optional<std::uint64_t> bytes = channel_bytes(value);
        if (!bytes) fail(path, what + ": a channel list that does not fit its attribute");
        part.bytes_per_pixel += *bytes;
      }
    }
    if (!multipart) break;
  }
  const auto header_end = static_cast<std::uint64_t>(in.tellg());
  std::uint64_t offsets = 0;  // bytes of offset tables, all parts; below 2^40
  for (const ExrPart& part : parts) {
    if (deep_flag || part.type.rfind("deep", 0) == 0)
      fail(path, "deep OpenEXR images are not masks");
    if (!part.window) continue;  // OpenEXR refuses a part without a data window
    const bool tiled = multipart ? part.type == "tiledimage" : tiled_flag;
    offsets += 8 * static_cast<std::uint64_t>(fewest_chunks(part, tiled));
    // Line and tile buffers hold whole chunks of every channel: bound the decoded image.
    const auto [width, height] = *part.window;
    check_decoded_size(path, width, height, part.bytes_per_pixel, max_pixels);
  }
  if (offsets > file_size - header_end)
    fail(path, "OpenEXR header: the chunk offset tables take " + std::to_string(offsets) +
                   " bytes, more than the file holds");
}

// Classic TIFF: the strips (or tiles) of the first directory, which is what OpenImageIO reads,
// must lie inside the file. libtiff decodes a truncated file with its missing rows as zeros and
// no error, so a truncated mask would otherwise be analysed as valid.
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

}  // namespace

void check_pixel_count(const std::string& path, std::int64_t width, std::int64_t height,
                       std::uint64_t max_pixels) {
  // Both are below 2^32 (an OpenEXR box, OpenImageIO's ints), so the product fits in 64 bits.
  if (static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height) > max_pixels)
    throw Error(ErrorCode::invalid_argument, "input",
                path + ": the image declares " + std::to_string(width) + "x" +
                    std::to_string(height) + " pixels, more than the " +
                    std::to_string(max_pixels) +
                    " a mask may hold (with its other slices; at most 2^28, " +
                    "one per 64 bytes of --max-memory)");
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
                    " a mask may take");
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
    check_exr(in, path, file_size, head, max_pixels);
  if (std::memcmp(head, "II*\0", 4) == 0 || std::memcmp(head, "MM\0*", 4) == 0)
    check_tiff(in, path, file_size, head[0] == 'I');
}

}  // namespace pdsgen::analyze
