// The image module's decoder (image_module.h, decode_image): the first channel of a PNG, TIFF or
// OpenEXR file through OpenImageIO, its header checked first (image_headers.h). Compiled into
// pdsgen_image.so; pdsgen (--density, --radius-map) and pdsanalyze (masks) read through it.
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "image_headers.h"
#include "image_module.h"
#include "pdsgen/error.h"

namespace pdsgen::io::detail {
namespace {

[[noreturn]] void fail(const std::string& path, const std::string& message) {
  throw Error(ErrorCode::io, "input", path + ": " + message);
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

// Checks the declared size against `budget` pixels before anything is allocated: a 20-byte PNG
// header can declare 65535 x 65535 pixels.
DecodedImage read_one(const std::string& path, std::uint64_t budget) {
  check_image_header(path, budget);
  // Only the documented formats: when the reader its extension names refuses a file,
  // OpenImageIO would otherwise try every reader it has (LibRaw among them) on the bytes.
  OIIO::attribute("try_all_readers", 0);
  // OpenEXR through its core library, the parser check_image_header ran: OpenImageIO 2.4's
  // default, OpenEXR's C++ library, reads some attributes differently and allocates what a
  // header declares.
  OIIO::attribute("openexr:core", 1);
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
  DecodedImage img;
  img.width = spec.width;
  img.height = spec.height;
  const std::size_t n =
      static_cast<std::size_t>(spec.width) * static_cast<std::size_t>(spec.height);
  img.values.resize(n);
  const OIIO::TypeDesc::BASETYPE base = static_cast<OIIO::TypeDesc::BASETYPE>(spec.format.basetype);
  // Read integers as integers: a 16-bit rank must not pass through a float conversion.
  const bool integer = base == OIIO::TypeDesc::UINT8 || base == OIIO::TypeDesc::UINT16;
  const bool eight = base == OIIO::TypeDesc::UINT8;
  if (integer) img.levels = eight ? 256 : 65536;
  // PNG and TIFF row by row, every channel: read_image() allocates a buffer of 64 MiB whatever
  // the image's size. OpenEXR and tiled files whole: OpenImageIO's OpenEXR reader mismatches
  // new[] and delete when it reads one scanline at a time (AddressSanitizer), and tiles have
  // no rows.
  const bool rows = spec.tile_width == 0 && std::string(in->format_name()) != "openexr";
  const auto width = static_cast<std::size_t>(spec.width);
  const std::size_t channels = rows ? static_cast<std::size_t>(spec.nchannels) : 1;
  const std::size_t buffer = rows ? width * channels : n;
  std::vector<std::uint16_t> ints(integer ? buffer : 0);
  std::vector<float> floats(integer ? 0 : buffer);
  // Channel 0 of pixel i of the buffer; OIIO widens 8-bit data to 16 bits by v * 257.
  const auto value = [&](std::size_t i) -> double {
    return integer ? (eight ? ints[i] / 257 : ints[i]) : floats[i];
  };
  const OIIO::TypeDesc type = integer ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::FLOAT;
  void* const data = integer ? static_cast<void*>(ints.data()) : floats.data();
  bool ok = true;
  if (!rows) {
    ok = in->read_image(0, 0, 0, 1, type, data);
    for (std::size_t i = 0; i < n && ok; ++i) img.values[i] = value(i);
  }
  for (int y = 0; y < spec.height && ok && rows; ++y) {
    ok = in->read_scanline(spec.y + y, spec.z, type, data);
    double* const out = img.values.data() + static_cast<std::size_t>(y) * width;
    for (std::size_t x = 0; x < width && ok; ++x) out[x] = value(x * channels);
  }
  if (!ok) fail_with(in->geterror());
  in->close();
  return img;
}

}  // namespace

void decode_image(const std::string& path, std::uint64_t max_pixels, DecodedImage& image,
                  ImageModuleResult& result) {
  run_in_module(
      result, "input", [&] { image = read_one(path, max_pixels); },
      [&](const char* what) { return path + ": " + what; });
}

}  // namespace pdsgen::io::detail
