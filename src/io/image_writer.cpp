// OpenImageIO image output with provenance metadata and no timestamps.
//
// Metadata by format (what each can carry and what OpenImageIO passes through):
// - all: "Software" and "ImageDescription" (the provenance as "key=value" lines);
// - EXR: also one string attribute per field, "pdsgen:seed" and so on;
// - PNG: also one tEXt chunk per field, keyword "pdsgen:seed" and so on;
// - TIFF: only the standard tags above (TIFF has no free-form attributes).
// OpenImageIO's EXR and TIFF writers stamp the current time as "DateTime" unless the spec holds
// that attribute; an empty one suppresses it, so the same command gives the same bytes (tested).
#include "image_writer.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "pdsgen/error.h"
#include "pdsgen/io/staged_image.h"

namespace pdsgen::io::detail {
namespace {

OIIO::TypeDesc oiio_type(SampleType type) {
  switch (type) {
    case SampleType::uint8:
      return OIIO::TypeDesc::UINT8;
    case SampleType::uint16:
      return OIIO::TypeDesc::UINT16;
    case SampleType::half:
      return OIIO::TypeDesc::HALF;
    case SampleType::float32:
      return OIIO::TypeDesc::FLOAT;
    case SampleType::float64:
      return OIIO::TypeDesc::DOUBLE;
  }
  return OIIO::TypeDesc::FLOAT;
}

const char* oiio_format(Format format) {
  switch (format) {
    case Format::exr:
      return "openexr";
    case Format::png:
      return "png";
    default:
      return "tiff";
  }
}

[[noreturn]] void fail(const ImageFile& file, const std::string& why) {
  throw Error(ErrorCode::io, "output", "cannot write '" + file.destination + "': " + why);
}

}  // namespace

void write_image_file(const ImageFile& file, int width, int height, int channels,
                      const float* values, const Provenance& provenance,
                      const std::vector<std::pair<std::string, std::string>>& extra) {
  // Created by format name, not by file name: the staged temporary has no image extension.
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(oiio_format(file.format));
  if (!out) fail(file, OIIO::geterror());

  OIIO::ImageSpec spec(width, height, channels, oiio_type(file.type));
  const std::vector<std::string> names[] = {
      {"Y"}, {"R", "G"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
  spec.channelnames = names[channels - 1];
  // Every channel is an independent pattern, none is alpha. OpenImageIO's PNG writer takes the
  // last of 2 or 4 channels as alpha whatever alpha_channel says, and divides the others by it
  // (it assumes premultiplied input) unless told the values are unassociated already.
  spec.alpha_channel = -1;
  spec.attribute("oiio:UnassociatedAlpha", 1);
  std::vector<std::pair<std::string, std::string>> fields = provenance_fields(provenance);
  fields.insert(fields.end(), extra.begin(), extra.end());
  std::string description;
  for (const auto& [key, value] : fields) description += key + "=" + value + "\n";
  spec.attribute("DateTime", "");  // see the top of this file: no timestamp
  spec.attribute("Software", provenance.software);
  spec.attribute("ImageDescription", description);
  if (file.format != Format::tiff) {
    for (const auto& [key, value] : fields) spec.attribute("pdsgen:" + key, value);
  }
  if (file.format == Format::exr) spec.attribute("compression", "zip");

  write_staged_image(*out, file.path, file.destination, spec, OIIO::TypeDesc::FLOAT, values);
}

}  // namespace pdsgen::io::detail
