// The output formats pdsgen writes, the sample types and mask kinds images can hold, and the
// rules that pair them. Everything here is decided from a file name and the options before any
// sampling, so a bad combination is a usage error and not a failure after minutes of work.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace pdsgen::io {

enum class Format {
  csv,   // text, header "x,y[,z]", one point per line
  txt,   // text, whitespace-separated, no header
  json,  // an object with the parameters and a "points" array
  ply,   // binary little-endian PLY, vertices only (Houdini, Blender)
  npy,   // NumPy array, float64, shape N x d
  exr,   // OpenEXR image (OpenImageIO)
  png,   // PNG image (OpenImageIO)
  tiff,  // TIFF image (OpenImageIO), .tif or .tiff
};

// The numeric type of an image's pixels or of a PLY file's coordinates.
enum class SampleType { uint8, uint16, half, float32, float64 };

// What an image holds; the rasterizers live in the core (pdsgen/mask.h).
enum class Mask {
  dots,       // the type's maximum at the pixel holding each point, 0 elsewhere
  distance,   // torus distance to the nearest point: pixels (float types), or d / R clamped to 1
  cells,      // the nearest point's stable random value in [0, 1) (cellular noise)
  threshold,  // a full-rank dither mask: (rank + 0.5) / N, or flat integer levels
};

// How a 3D pattern becomes images.
enum class VolumeLayout {
  slices,  // one file per z-slice; the file name holds a printf-style counter such as %03d
  atlas,   // one 2D image: slices left to right, top to bottom, ceil(sqrt(D)) columns
};

// ASCII lower case (no locale).
std::string lowercase(std::string_view text);

// The extension of the last component of `path`, lower case with its dot (".csv"); empty when
// the file name has no dot.
std::string extension_of(std::string_view path);

// The format named by a path's extension (case-insensitive). Throws pdsgen::Error
// (invalid_argument, field "output") listing the known extensions when there is none.
Format format_from_path(std::string_view path);

// ".csv .txt .json .ply .npy .exr .png .tif .tiff", for messages and help.
std::string known_extensions();

bool is_image(Format format);

// The type a format uses when --type is not given; nullopt for formats whose values are always
// exact doubles (csv, txt, json, npy).
std::optional<SampleType> default_type(Format format);

// The type to write `format` with: `requested` if the format can hold it, the default if nothing
// was requested or the format has no type choice. Throws pdsgen::Error(invalid_argument,
// field "type") naming the types the format accepts.
std::optional<SampleType> resolve_type(Format format, std::optional<SampleType> requested);

std::string_view name(Format format);        // "csv", "exr", ...
std::string_view name(SampleType type);      // "uint8", "uint16", "half", "float", "double"
std::string_view name(Mask mask);            // "dots", "distance", "cells", "threshold"
std::string_view name(VolumeLayout layout);  // "slices", "atlas"

}  // namespace pdsgen::io
