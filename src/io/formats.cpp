// Extension to format mapping and the per-format rules for sample types.
#include "pdsgen/io/formats.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <string>
#include <utility>
#include <vector>

#include "pdsgen/error.h"
#include "pdsgen/io/names.h"

namespace pdsgen::io {
namespace {

struct Extension {
  std::string_view text;
  Format format;
};

constexpr std::array<Extension, 9> kExtensions{{
    {".csv", Format::csv},
    {".txt", Format::txt},
    {".json", Format::json},
    {".ply", Format::ply},
    {".npy", Format::npy},
    {".exr", Format::exr},
    {".png", Format::png},
    {".tif", Format::tiff},
    {".tiff", Format::tiff},
}};

// The types each format can hold, its default first. Text formats and .npy have none: they
// always hold the exact doubles.
std::vector<SampleType> accepted_types(Format format) {
  switch (format) {
    case Format::png:
      return {SampleType::uint8, SampleType::uint16};
    case Format::exr:
      return {SampleType::half, SampleType::float32};
    // No half for TIFF: OpenImageIO's TIFF writer would silently store it as float.
    case Format::tiff:
      return {SampleType::uint16, SampleType::uint8, SampleType::float32};
    case Format::ply:
      return {SampleType::float32, SampleType::float64};
    default:
      return {};
  }
}

}  // namespace

std::string lowercase(std::string_view text) {
  std::string out(text);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

std::string extension_of(std::string_view path) {
  const std::size_t slash = path.find_last_of('/');
  const std::string_view file = slash == std::string_view::npos ? path : path.substr(slash + 1);
  const std::size_t dot = file.find_last_of('.');
  return dot == std::string_view::npos ? "" : lowercase(file.substr(dot));
}

Format format_from_path(std::string_view path) {
  const std::string extension = extension_of(path);
  for (const Extension& known : kExtensions) {
    if (extension == known.text) return known.format;
  }
  const std::string what =
      extension.empty() ? "has no extension" : "has the unknown extension '" + extension + "'";
  throw Error(ErrorCode::invalid_argument, "output",
              "'" + std::string(path) + "' " + what + "; known: " + known_extensions());
}

std::string known_extensions() {
  std::string out;
  for (const Extension& known : kExtensions) {
    if (!out.empty()) out += ' ';
    out += known.text;
  }
  return out;
}

bool is_image(Format format) {
  return format == Format::exr || format == Format::png || format == Format::tiff;
}

std::optional<SampleType> default_type(Format format) {
  const std::vector<SampleType> types = accepted_types(format);
  if (types.empty()) return std::nullopt;
  return types.front();
}

std::optional<SampleType> resolve_type(Format format, std::optional<SampleType> requested) {
  const std::vector<SampleType> types = accepted_types(format);
  if (types.empty()) return std::nullopt;
  if (!requested) return types.front();
  if (std::find(types.begin(), types.end(), *requested) != types.end()) return requested;
  std::string accepted;
  for (SampleType type : types) {
    if (!accepted.empty()) accepted += ", ";
    accepted += name(type);
  }
  throw Error(ErrorCode::invalid_argument, "type",
              std::string(name(*requested)) + " is not supported by ." + std::string(name(format)) +
                  " (it takes " + accepted + ")");
}

std::string_view name(Format format) {
  return name_in(kFormatNames, format);
}

std::string_view name(SampleType type) {
  return name_in(kSampleTypeNames, type);
}

std::string_view name(Mask mask) {
  return name_in(kMaskNames, mask);
}

std::string_view name(VolumeLayout layout) {
  return name_in(kLayoutNames, layout);
}

}  // namespace pdsgen::io
