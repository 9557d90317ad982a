// OpenImageIO-backed mask reader and picture writer (images.h).
#include "images.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <optional>

#include <OpenImageIO/imageio.h>
#include <pdsgen/error.h>

#include "image_headers.h"
#include "pdsgen/io/slice_counter.h"

namespace pdsgen::analyze {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw Error(ErrorCode::io, "input", path + ": " + message);
}

[[noreturn]] void refuse(const std::string& path, const std::string& message) {
  throw Error(ErrorCode::invalid_argument, "input", path + ": " + message);
}

// libpng prints its errors on stderr ("libpng error: IHDR: CRC error") before OpenImageIO reports
// them again as its own: while OpenImageIO reads, the C library's stderr is a memory stream, so
// a bad file gives one line. glibc allows assigning stderr; OpenImageIO's threads, if any print
// meanwhile, are captured too.
class CapturedStderr {
 public:
  CapturedStderr() {
#ifdef __GLIBC__
    capture_ = open_memstream(&text_, &size_);
    if (capture_) {
      saved_ = stderr;
      stderr = capture_;
    }
#endif
  }
  ~CapturedStderr() {
    if (capture_) {
      stderr = saved_;
      std::fclose(capture_);
    }
    std::free(text_);
  }
  CapturedStderr(const CapturedStderr&) = delete;
  CapturedStderr& operator=(const CapturedStderr&) = delete;

  // What was printed so far, its first line without libpng's prefix: the cause when
  // OpenImageIO's own message is empty.
  std::string first_line() {
    if (!capture_ || std::fflush(capture_) != 0 || !text_) return "";
    std::string line(text_, size_);
    line = line.substr(0, line.find('\n'));
    const std::string prefix = "libpng error: ";
    return line.rfind(prefix, 0) == 0 ? line.substr(prefix.size()) : line;
  }

 private:
  std::FILE* capture_ = nullptr;
  std::FILE* saved_ = nullptr;
  char* text_ = nullptr;
  std::size_t size_ = 0;
};

struct Image {
  int width = 0, height = 0;
  std::uint64_t levels = 0;
  std::vector<double> values;
};

// Opens `path` and checks its declared size against what may still be read (`budget` pixels)
// before anything is allocated: a 20-byte PNG header can declare 65535 x 65535 pixels.
Image read_one(const std::string& path, std::uint64_t budget) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) fail(path, "is a directory");
  check_image_header(path, budget);
  // The samples as stored: OpenImageIO would otherwise multiply a PNG's (or an unassociated
  // TIFF's) other channels by the last one, taking it for alpha.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  CapturedStderr library_output;
  // OpenImageIO's first line (OpenEXR reports the cause, then what followed from it) without
  // the file name it adds; libpng's line when OpenImageIO gives none.
  const auto fail_with = [&](std::string message) {
    message = message.substr(0, message.find('\n'));
    const std::string prefix = "EXR Error (" + path + "): ";
    if (message.rfind(prefix, 0) == 0) message.erase(0, prefix.size());
    fail(path, message.empty() ? library_output.first_line() : message);
  };
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) fail_with(OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.depth > 1) fail(path, "volume images are not supported; use slices or an atlas");
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
    fail(path, "the image declares no pixels");
  check_pixel_count(path, spec.width, spec.height, budget);
  check_decoded_size(path, spec.width, spec.height, spec.pixel_bytes(true), budget);
  Image img;
  img.width = spec.width;
  img.height = spec.height;
  const std::size_t n =
      static_cast<std::size_t>(spec.width) * static_cast<std::size_t>(spec.height);
  img.values.resize(n);
  const OIIO::TypeDesc::BASETYPE base = static_cast<OIIO::TypeDesc::BASETYPE>(spec.format.basetype);
  bool ok = false;
  if (base == OIIO::TypeDesc::UINT8 || base == OIIO::TypeDesc::UINT16) {
    // Read integers as integers: a 16-bit rank must not pass through a float conversion.
    std::vector<std::uint16_t> px(n);
    ok = in->read_image(0, 0, 0, 1, OIIO::TypeDesc::UINT16, px.data());
    const bool eight = base == OIIO::TypeDesc::UINT8;
    img.levels = eight ? 256 : 65536;
    // OIIO widens 8-bit data to 16 bits by v * 257.
    for (std::size_t i = 0; i < n; ++i) img.values[i] = eight ? px[i] / 257 : px[i];
  } else {
    std::vector<float> px(n);
    ok = in->read_image(0, 0, 0, 1, OIIO::TypeDesc::FLOAT, px.data());
    for (std::size_t i = 0; i < n; ++i) img.values[i] = px[i];
  }
  if (!ok) fail_with(in->geterror());
  in->close();
  return img;
}

bool exists(const std::string& path) {
  return std::ifstream(path).good();
}

// The counter of a slice pattern, or nullopt for a plain file name; any other '%' in the file
// name is refused (a '%' in a directory is literal).
std::optional<io::SliceCounter> find_counter(const std::string& path) {
  std::string error;
  const std::optional<io::SliceCounter> counter = io::find_slice_counter(path, error);
  if (!error.empty()) refuse(path, error);
  return counter;
}

}  // namespace

Mask read_mask(const std::string& path, int atlas_depth, std::uint64_t max_pixels) {
  // Only the documented formats: when the reader its extension names refuses a file,
  // OpenImageIO would otherwise try every reader it has (LibRaw among them) on the bytes.
  OIIO::attribute("try_all_readers", 0);
  // OpenEXR through its core library, the parser check_image_header ran: OpenImageIO 2.4's
  // default, OpenEXR's C++ library, reads some attributes differently and allocates what a
  // header declares.
  OIIO::attribute("openexr:core", 1);
  Mask mask;
  if (const std::optional<io::SliceCounter> counter = find_counter(path)) {
    std::vector<Image> slices;
    std::uint64_t budget = max_pixels;
    for (int z = 0; z < std::numeric_limits<int>::max(); ++z) {
      const std::string name = io::slice_name(path, *counter, z);
      if (!exists(name)) break;
      slices.push_back(read_one(name, budget));
      const Image& s = slices.back();
      if (s.width != slices[0].width || s.height != slices[0].height ||
          s.levels != slices[0].levels)
        fail(name, "slice size or type differs from slice 0");
      budget -= s.values.size();
    }
    if (slices.empty()) fail(path, "no slice found (slice 0 is missing)");
    mask.size = {static_cast<std::size_t>(slices[0].width),
                 static_cast<std::size_t>(slices[0].height), slices.size()};
    mask.levels = slices[0].levels;
    mask.values.reserve(max_pixels - budget);
    for (const Image& s : slices)
      mask.values.insert(mask.values.end(), s.values.begin(), s.values.end());
    return mask;
  }
  Image img = read_one(io::literal_name(path), max_pixels);
  mask.levels = img.levels;
  if (atlas_depth <= 0) {
    mask.size = {static_cast<std::size_t>(img.width), static_cast<std::size_t>(img.height), 1};
    mask.values = std::move(img.values);
    return mask;
  }
  // 64-bit: atlas_depth may be as large as an int holds.
  const std::int64_t depth = atlas_depth;
  const auto columns = static_cast<std::int64_t>(std::ceil(std::sqrt(static_cast<double>(depth))));
  const std::int64_t rows = (depth + columns - 1) / columns;
  if (img.width % columns != 0 || img.height % rows != 0)
    fail(path, "a " + std::to_string(img.width) + "x" + std::to_string(img.height) +
                   " image is not an atlas of " + std::to_string(atlas_depth) + " slices (" +
                   std::to_string(columns) + " columns, " + std::to_string(rows) + " rows)");
  // columns <= width and rows <= height here, so the slices fit in the image.
  const std::size_t w = img.width / columns, h = img.height / rows;
  mask.size = {w, h, static_cast<std::size_t>(atlas_depth)};
  mask.values.resize(w * h * atlas_depth);
  for (std::size_t z = 0; z < mask.size[2]; ++z) {
    const std::size_t x0 = (z % columns) * w, y0 = (z / columns) * h;
    for (std::size_t y = 0; y < h; ++y)
      for (std::size_t x = 0; x < w; ++x)
        mask.values[(z * h + y) * w + x] = img.values[(y0 + y) * img.width + x0 + x];
  }
  return mask;
}

void write_mask(const std::string& path, const Mask& mask) {
  if (mask.size[2] != 1) throw Error(ErrorCode::invalid_argument, "mask", "write_mask: 2D only");
  const int w = static_cast<int>(mask.size[0]), h = static_cast<int>(mask.size[1]);
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw Error(ErrorCode::io, "mask", path + ": " + OIIO::geterror());
  const OIIO::TypeDesc type = mask.levels == 256     ? OIIO::TypeDesc::UINT8
                              : mask.levels == 65536 ? OIIO::TypeDesc::UINT16
                                                     : OIIO::TypeDesc::FLOAT;
  bool ok = out->open(path, OIIO::ImageSpec(w, h, 1, type));
  if (type == OIIO::TypeDesc::FLOAT) {
    const std::vector<float> px(mask.values.begin(), mask.values.end());
    ok = ok && out->write_image(OIIO::TypeDesc::FLOAT, px.data());
  } else {
    std::vector<std::uint16_t> px(mask.values.size());
    for (std::size_t i = 0; i < px.size(); ++i) px[i] = static_cast<std::uint16_t>(mask.values[i]);
    // OIIO converts 16-bit input to the file's 8 bits by rescaling: give it v * 257.
    if (type == OIIO::TypeDesc::UINT8)
      for (auto& v : px) v = static_cast<std::uint16_t>(v * 257);
    ok = ok && out->write_image(OIIO::TypeDesc::UINT16, px.data());
  }
  if (!ok || !out->close()) throw Error(ErrorCode::io, "mask", path + ": " + out->geterror());
}

void write_grey_image(const std::string& path, int width, int height,
                      const std::vector<std::uint8_t>& pixels) {
  auto out = OIIO::ImageOutput::create(path);
  if (!out) throw Error(ErrorCode::io, "plot", path + ": " + OIIO::geterror());
  OIIO::ImageSpec spec(width, height, 1, OIIO::TypeDesc::UINT8);
  spec.attribute("Software", "pdsanalyze");
  if (!out->open(path, spec) || !out->write_image(OIIO::TypeDesc::UINT8, pixels.data()) ||
      !out->close())
    throw Error(ErrorCode::io, "plot", path + ": " + out->geterror());
}

}  // namespace pdsgen::analyze
