// Named tests for what fuzzing and review found in the readers of user files: the
// mask reader's slice pattern is never a printf format and declared image sizes are checked
// before allocation; the in-memory point parsers agree with the file readers.
#include <catch2/catch.hpp>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <tuple>
#include <vector>

#include <unistd.h>

#include <OpenEXR/openexr.h>
#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imageio.h>

#include "images.h"
#include "pdsgen/error.h"
#include "pdsgen/io/read_points.h"

namespace {

namespace fs = std::filesystem;
using pdsgen::Error;
using pdsgen::ErrorCode;
using pdsgen::analyze::Mask;
using pdsgen::analyze::read_mask;

struct ScratchDir {
  fs::path path = fs::temp_directory_path() / ("pdsgen_fuzz_tests_" + std::to_string(::getpid()));
  ScratchDir() { fs::create_directories(path); }
  ~ScratchDir() { fs::remove_all(path); }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

void write_bytes(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// A file of data/fuzz/regressions/, less the fuzz target's selector byte (targets.h).
std::string regression_input(const std::string& name) {
  std::ifstream in(std::string(PDSGEN_FUZZ_DATA) + "/regressions/" + name, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  REQUIRE(bytes.size() > 1);
  return bytes.substr(1);
}

ErrorCode code_of(const std::string& path, int atlas_depth = 0) {
  try {
    read_mask(path, atlas_depth);
  } catch (const Error& e) {
    CHECK(std::string(e.what()).find(path) != std::string::npos);
    return e.code();
  }
  FAIL("read_mask accepted " << path);
  return ErrorCode::io;
}

Mask tiny_mask(std::size_t w, std::size_t h) {
  Mask m;
  m.size = {w, h, 1};
  m.levels = 256;
  for (std::size_t i = 0; i < w * h; ++i) m.values.push_back(static_cast<double>(i % 256));
  return m;
}

// The bytes of `path`.
std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string int32_bytes(std::uint32_t v) {
  return std::string{static_cast<char>(v), static_cast<char>(v >> 8), static_cast<char>(v >> 16),
                     static_cast<char>(v >> 24)};
}

// An OpenEXR attribute as stored: name\0 type\0 int32 size, value.
std::string exr_attribute(const std::string& name, const std::string& type,
                          const std::string& value) {
  return name + '\0' + type + '\0' + int32_bytes(static_cast<std::uint32_t>(value.size())) + value;
}

// Where the OpenEXR attribute starting at `at` ends (values under 64 KiB: small headers only).
std::size_t exr_attribute_end(const std::string& exr, std::size_t at) {
  const std::size_t type = exr.find('\0', at) + 1;
  const std::size_t size = exr.find('\0', type) + 1;
  return size + 4 +
         (static_cast<std::uint8_t>(exr[size]) | static_cast<std::uint8_t>(exr[size + 1]) << 8);
}

// Where the attribute `name` of a single-part OpenEXR file starts, or where its header ends
// (the terminating \0) when `name` is empty or absent.
std::size_t exr_attribute_at(const std::string& exr, const std::string& name) {
  std::size_t at = 8;
  while (exr.at(at) != '\0' && (name.empty() || exr.compare(at, name.size() + 1, name + '\0') != 0))
    at = exr_attribute_end(exr, at);
  return at;
}

// `exr` with the attribute `name` replaced by `attribute` (added at the end if absent).
std::string with_attribute(std::string exr, const std::string& name, const std::string& attribute) {
  const std::size_t at = exr_attribute_at(exr, name);
  if (exr[at] == '\0') return exr.insert(at, attribute);
  return exr.replace(at, exr_attribute_end(exr, at) - at, attribute);
}

}  // namespace

TEST_CASE("read_mask refuses a declared image size over the cap before allocating",
          "[fuzz][mask]") {
  const ScratchDir dir;
  // IHDR, a 3-byte IDAT and IEND: 65535 x 65535 16-bit grey.
  write_bytes(dir / "huge.png", regression_input("mask_image/png_declares_65535x65535"));
  // 65535^2 pixels would be ~50 GB as doubles plus the 16-bit copy: refused from the header.
  CHECK_THROWS_WITH(read_mask(dir / "huge.png"), Catch::Contains("huge.png") &&
                                                     Catch::Contains("65535x65535") &&
                                                     Catch::Contains("more than the 268435456"));
  CHECK(code_of(dir / "huge.png") == ErrorCode::invalid_argument);
  // The cap counts all slices together.
  pdsgen::analyze::write_mask(dir / "v_0.png", tiny_mask(8, 8));
  pdsgen::analyze::write_mask(dir / "v_1.png", tiny_mask(8, 8));
  CHECK(read_mask(dir / "v_%d.png", 0, 128).size[2] == 2);
  CHECK_THROWS_WITH(read_mask(dir / "v_%d.png", 0, 127), Catch::Contains("v_1.png"));
}

TEST_CASE("read_mask has OpenEXR check a header before it allocates what the header declares",
          "[fuzz][mask]") {
  const ScratchDir dir;
  // Found by fuzz_mask_image: a 1.4 KB EXR whose string attribute declares ~2 GB, which
  // OpenEXR allocated and zeroed before failing.
  write_bytes(dir / "attr.exr", regression_input("mask_image/openexr_string_attribute_2gb"));
  CHECK_THROWS_WITH(read_mask(dir / "attr.exr"), Catch::Contains("attr.exr") &&
                                                     Catch::Contains("'pdsgen:software'") &&
                                                     Catch::Contains("Invalid size 2004117103"));
  // A valid float mask, then the same with its data window grown to 2^31 x 2^31 pixels (past
  // what OpenEXR allows: a corrupt file), then to 65536 x 65536 (over the pixel cap).
  Mask m = tiny_mask(4, 2);
  m.levels = 0;
  pdsgen::analyze::write_mask(dir / "ok.exr", m);
  CHECK(read_mask(dir / "ok.exr").size == std::array<std::size_t, 3>{4, 2, 1});
  std::ifstream ok(dir / "ok.exr", std::ios::binary);
  std::string exr((std::istreambuf_iterator<char>(ok)), std::istreambuf_iterator<char>());
  const std::size_t window = exr.find(std::string("dataWindow\0box2i\0", 17));
  REQUIRE(window != std::string::npos);
  // xmin ymin xmax ymax after the 4-byte size: make xmax and ymax 2^31 - 1 from -2^31 + 1.
  exr.replace(window + 21, 16,
              std::string("\x01\x00\x00\x80\x01\x00\x00\x80"
                          "\xff\xff\xff\x7f\xff\xff\xff\x7f",
                          16));
  write_bytes(dir / "window.exr", exr);
  CHECK_THROWS_WITH(read_mask(dir / "window.exr"),
                    Catch::Contains("window.exr") && Catch::Contains("Invalid data window"));
  CHECK(code_of(dir / "window.exr") == ErrorCode::io);
  exr.replace(window + 21, 16, std::string(8, '\0') + std::string("\xff\xff\0\0\xff\xff\0\0", 8));
  write_bytes(dir / "cap.exr", exr);
  CHECK_THROWS_WITH(read_mask(dir / "cap.exr"), Catch::Contains("cap.exr") &&
                                                    Catch::Contains("65536x65536") &&
                                                    Catch::Contains("more than the 268435456"));
  CHECK(code_of(dir / "cap.exr") == ErrorCode::invalid_argument);
}

TEST_CASE("read_mask checks every size a PNG or OpenEXR header declares against the file",
          "[fuzz][mask]") {
  const ScratchDir dir;
  // Found by fuzz_mask_image: a 600-byte PNG whose text chunk declares 1.9 GB, which libpng
  // allocated before reading it.
  write_bytes(dir / "chunk.png", regression_input("mask_image/png_text_chunk_1.9gb"));
  CHECK_THROWS_WITH(read_mask(dir / "chunk.png"), Catch::Contains("chunk.png") &&
                                                      Catch::Contains("PNG chunk 'tEXt'") &&
                                                      Catch::Contains("more than the file holds"));
  CHECK(code_of(dir / "chunk.png") == ErrorCode::io);

  // Found by fuzz_mask_image: OpenEXR's C++ library reads the size of a fixed-size type (16
  // bytes for a box2i) and a channel list up to its empty name, whatever the attribute
  // declares; the rest was read as other attributes, one a 2 GB string.
  write_bytes(dir / "box.exr", regression_input("mask_image/openexr_box2i_declared_80_bytes"));
  CHECK_THROWS_WITH(read_mask(dir / "box.exr"),
                    Catch::Contains("Attribute 'dataWindow': Invalid size 80 (exp 'box2i'"));
  write_bytes(dir / "chlist.exr", regression_input("mask_image/openexr_chlist_past_its_attribute"));
  // The channel name OpenEXR quotes holds bytes that are not text: printed as '?'.
  CHECK_THROWS_WITH(read_mask(dir / "chlist.exr"),
                    Catch::Contains("Out of data parsing 'channels', last channel '????????Y'"));

  Mask m = tiny_mask(4, 2);
  m.levels = 0;
  pdsgen::analyze::write_mask(dir / "ok.exr", m);
  const std::string exr = read_bytes(dir / "ok.exr");
  auto refused = [&](const std::string& name, const std::string& bytes) {
    write_bytes(dir / name, bytes);
    return code_of(dir / name);
  };
  // A string in a string vector declaring 2 GB, in an attribute of 6 bytes.
  const std::string strings =
      exr_attribute("names", "stringvector", int32_bytes(0x78000018) + "ab");
  CHECK(refused("strings.exr", with_attribute(exr, "", strings)) == ErrorCode::io);
  CHECK_THROWS_WITH(read_mask(dir / "strings.exr"),
                    Catch::Contains("'names'") && Catch::Contains("Invalid size (2013265944)"));
  // A preview image larger than its attribute.
  const std::string preview =
      exr_attribute("preview", "preview", int32_bytes(30000) + int32_bytes(30000) + "rgba");
  CHECK(refused("preview.exr", with_attribute(exr, "", preview)) == ErrorCode::io);
  // A chunkCount the data window contradicts: OpenEXR counts the chunks itself, so nothing is
  // allocated for 2^31 - 1 of them and the mask reads.
  const std::string chunks = exr_attribute("chunkCount", "int", int32_bytes(0x7fffffff));
  write_bytes(dir / "chunks.exr", with_attribute(exr, "", chunks));
  CHECK(read_mask(dir / "chunks.exr").values == m.values);
  // An offset table that cannot be in a file of a few hundred bytes: a data window of
  // 1 x 2^22 lines within the pixel cap (8 bytes of offset for every chunk of 16 lines,
  // write_mask's ZIP compression).
  const std::string tall =
      exr_attribute("dataWindow", "box2i",
                    int32_bytes(0) + int32_bytes(0) + int32_bytes(0) + int32_bytes((1u << 22) - 1));
  CHECK(refused("tall.exr", with_attribute(exr, "dataWindow", tall)) == ErrorCode::io);
  CHECK_THROWS_WITH(read_mask(dir / "tall.exr"),
                    Catch::Contains("chunk table size (2097152) too big for file size"));
  // Deep data is no mask: a deep image, and the deep flag (bit 11 of the version word) on a
  // scanline file, a corrupt header.
  {
    OIIO::ImageSpec spec(4, 2, 1, OIIO::TypeDesc::FLOAT);
    spec.deep = true;
    const OIIO::DeepData samples(spec);
    auto out = OIIO::ImageOutput::create(dir / "deep.exr");
    REQUIRE(out);
    REQUIRE(out->open(dir / "deep.exr", spec));
    REQUIRE(out->write_deep_image(samples));
    REQUIRE(out->close());
    CHECK_THROWS_WITH(read_mask(dir / "deep.exr"), Catch::Contains("deep OpenEXR images"));
  }
  std::string deep = exr;
  deep[5] = static_cast<char>(deep[5] | 0x08);
  CHECK(refused("deep_flag.exr", deep) == ErrorCode::io);
  // Five float channels are 20 bytes a pixel: more than 16 at the pixel cap, within it when the
  // image has fewer pixels than the cap allows.
  std::string channels;
  for (const char* c : {"A", "B", "G", "R", "Y"})
    channels += std::string(c) + '\0' + int32_bytes(2) + std::string(4, '\0') + int32_bytes(1) +
                int32_bytes(1);
  const std::string five =
      with_attribute(exr, "channels", exr_attribute("channels", "chlist", channels + '\0'));
  write_bytes(dir / "five.exr", five);
  CHECK_THROWS_WITH(read_mask(dir / "five.exr", 0, 8),
                    Catch::Contains("4x2 pixels of 20 bytes") &&
                        Catch::Contains("more than the 128 bytes an image"));
  CHECK_THROWS_AS(read_mask(dir / "five.exr", 0, 8), Error);
  // The untouched file still reads, at exactly its size.
  CHECK(read_mask(dir / "ok.exr", 0, 8).values == m.values);
  // Other formats are checked from the header OpenImageIO has read: five float channels in a
  // TIFF, then four.
  for (const int channels : {5, 4}) {
    const std::string tif = dir / ("c" + std::to_string(channels) + ".tif");
    auto out = OIIO::ImageOutput::create(tif);
    REQUIRE(out);
    const std::vector<float> pixels(8 * static_cast<std::size_t>(channels), 0.5F);
    REQUIRE(out->open(tif, OIIO::ImageSpec(4, 2, channels, OIIO::TypeDesc::FLOAT)));
    REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
    REQUIRE(out->close());
    if (channels == 5)
      CHECK_THROWS_WITH(read_mask(tif, 0, 8), Catch::Contains("4x2 pixels of 20 bytes"));
    else
      CHECK(read_mask(tif, 0, 8).values == std::vector<double>(8, 0.5));
  }
}

TEST_CASE("read_mask's header checks accept every OpenEXR layout OpenImageIO writes",
          "[fuzz][mask]") {
  // OpenEXR's strict header parse and offset-table check accept what OpenImageIO writes, and
  // its core library decodes the same pixels: every compression, scanline and tiled, single
  // part and multipart, on an image of more chunks than the header's size. DWAA and DWAB are
  // decoded from OpenEXR 3.1.8 on; before, a file stored so is refused with a line saying so.
  int major = 0, minor = 0, patch = 0;
  const char* extra = nullptr;
  exr_get_library_version(&major, &minor, &patch, &extra);
  const bool decodes_dwa = std::tuple(major, minor, patch) >= std::tuple(3, 1, 8);
  const ScratchDir dir;
  const int width = 37, height = 300;
  std::vector<float> pixels(static_cast<std::size_t>(width) * height);
  for (std::size_t i = 0; i < pixels.size(); ++i) pixels[i] = static_cast<float>(i % 251) / 251;
  for (const char* compression :
       {"none", "rle", "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"}) {
    for (const int tile : {0, 16}) {
      for (const int parts : {1, 2}) {
        CAPTURE(compression, tile, parts);
        const std::string path = dir / "layout.exr";
        OIIO::ImageSpec spec(width, height, 1, OIIO::TypeDesc::FLOAT);
        spec.attribute("compression", compression);
        spec.tile_width = spec.tile_height = tile;
        std::vector<OIIO::ImageSpec> specs(static_cast<std::size_t>(parts), spec);
        auto out = OIIO::ImageOutput::create(path);
        REQUIRE(out);
        REQUIRE(out->open(path, parts, specs.data()));
        for (int part = 0; part < parts; ++part) {
          if (part > 0) REQUIRE(out->open(path, specs[1], OIIO::ImageOutput::AppendSubimage));
          REQUIRE(out->write_image(OIIO::TypeDesc::FLOAT, pixels.data()));
        }
        REQUIRE(out->close());
        // The version word says multipart (bit 12) or, for one part, tiled (bit 9).
        const std::string bytes = read_bytes(path);
        CHECK((bytes[5] & 0x10) == (parts == 2 ? 0x10 : 0));
        if (parts == 1) CHECK((bytes[5] & 0x02) == (tile > 0 ? 0x02 : 0));
        auto in = OIIO::ImageInput::open(path);
        REQUIRE(in);
        const std::string stored = in->spec().get_string_attribute("compression");
        if (!decodes_dwa && (stored == "dwaa" || stored == "dwab")) {
          CHECK_THROWS_WITH(read_mask(path), Catch::Contains("cannot decode DWAA or DWAB"));
          continue;
        }
        const Mask mask = read_mask(path);
        CHECK(mask.size == std::array<std::size_t, 3>{width, height, 1});
        // Lossless but for PXR24 (floats to 24 bits) and DWA; B44 leaves float channels as they
        // are.
        double error = 0;
        for (std::size_t i = 0; i < pixels.size() && i < mask.values.size(); ++i)
          error = std::max(error, std::abs(mask.values[i] - pixels[i]));
        if (stored == "pxr24")
          CHECK(error < 1e-4);
        else if (stored != "dwaa" && stored != "dwab")
          CHECK(error == 0);
      }
    }
  }
}

TEST_CASE("read_mask takes one %d counter and never uses the path as a format", "[fuzz][mask]") {
  const ScratchDir dir;
  for (int z = 0; z < 3; ++z) {
    pdsgen::analyze::write_mask(dir / ("s_00" + std::to_string(z) + ".png"), tiny_mask(4, 2));
    pdsgen::analyze::write_mask(dir / ("p_  " + std::to_string(z) + ".png"), tiny_mask(4, 2));
  }
  CHECK(read_mask(dir / "s_%03d.png").size == std::array<std::size_t, 3>{4, 2, 3});
  CHECK(read_mask(dir / "p_%3d.png").size[2] == 3);
  // Formats that would read a missing argument or write through one are never run: without a
  // counter they name a file literally ("%%" standing for '%'), here a missing one...
  for (const char* name : {"s_%s.png", "s_%n.png", "s_%x.png", "s_%99d.png", "s_%0123d.png",
                           "s_%.png", "s_%", "s_%-3d.png"}) {
    CAPTURE(name);
    CHECK(code_of(dir / name) == ErrorCode::io);
  }
  pdsgen::analyze::write_mask(dir / "s_%n.png", tiny_mask(4, 2));
  CHECK(read_mask(dir / "s_%n.png").size[2] == 1);
  pdsgen::analyze::write_mask(dir / "s_%d.png", tiny_mask(4, 2));
  CHECK(read_mask(dir / "s_%%d.png").size[2] == 1);
  // ...and beside a counter they are ambiguous: refused.
  for (const char* name : {"s_%03d_%d.png", "s_%03d_%s.png", "s_%n_%03d.png"}) {
    CAPTURE(name);
    CHECK(code_of(dir / name) == ErrorCode::invalid_argument);
  }
  // A '%' in a directory is an ordinary character: this is one (missing) file.
  CHECK(code_of(dir / "100%s/mask.png") == ErrorCode::io);
}

TEST_CASE("read_mask computes an atlas of any depth without overflow", "[fuzz][mask]") {
  const ScratchDir dir;
  pdsgen::analyze::write_mask(dir / "a.png", tiny_mask(6, 4));
  CHECK(read_mask(dir / "a.png", 6).size == std::array<std::size_t, 3>{2, 2, 6});
  CHECK(code_of(dir / "a.png", INT_MAX) == ErrorCode::io);  // not an atlas of INT_MAX slices
}

TEST_CASE("parse_point_file and parse_points read bytes as the file readers read files",
          "[fuzz][points]") {
  const ScratchDir dir;
  const std::string csv = "x,y\n1.5,2\n3,4.25\n";
  write_bytes(dir / "p.csv", csv);
  const pdsgen::io::PointFile from_file = pdsgen::io::read_point_file(dir / "p.csv");
  const pdsgen::io::PointFile from_memory = pdsgen::io::parse_point_file("p.csv", csv);
  CHECK(from_memory.positions == from_file.positions);
  CHECK(from_memory.dimension == 2);
  const pdsgen::PointSet set =
      pdsgen::io::parse_points("p.csv", csv, 2, {8, 8, 1}, pdsgen::Boundary::periodic);
  CHECK(set.positions == from_file.positions);
  CHECK_THROWS_WITH(
      pdsgen::io::parse_points("in.csv", csv, 2, {2, 8, 1}, pdsgen::Boundary::periodic),
      Catch::StartsWith("in.csv:3: x = 3 is outside the tile"));
  CHECK_THROWS_WITH(pdsgen::io::parse_point_file("in.xyz", csv),
                    Catch::StartsWith("in.xyz: unknown point-list extension"));
}
