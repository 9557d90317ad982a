// Checks of what an image file's header declares, made before the decoder trusts it
// (image_decoder.cpp).
// libpng and OpenEXR allocate what a header declares while a file is opened, long before the
// image size is known to the caller: a 1 KB file can make them allocate gigabytes.
#pragma once

#include <cstdint>
#include <string>

namespace pdsgen::io {

// The most bytes a pixel of an image may take decoded, all channels together: four 32-bit
// floats (RGBA). An image of `max_pixels` pixels (read_image_grid) may decode to this many bytes
// each; a smaller one may have more channels. Decoders buffer whole chunks of every channel, so an
// image declaring thousands of channels is refused before they allocate.
inline constexpr std::uint64_t kMaxBytesPerPixel = 16;

// Throws pdsgen::Error(invalid_argument) naming the file when width x height (both positive
// and below 2^32) is more than `max_pixels`.
void check_pixel_count(const std::string& path, std::int64_t width, std::int64_t height,
                       std::uint64_t max_pixels);

// Throws pdsgen::Error(invalid_argument) naming the file when width x height pixels of
// `bytes_per_pixel` bytes are more than kMaxBytesPerPixel * `max_pixels` bytes.
void check_decoded_size(const std::string& path, std::int64_t width, std::int64_t height,
                        std::uint64_t bytes_per_pixel, std::uint64_t max_pixels);

// Checks the header of a PNG, classic TIFF or OpenEXR file (recognised by its magic number,
// whatever its extension; any other file passes) and throws pdsgen::Error naming the file when:
//   io                a PNG chunk declares more bytes than the file holds, or a PNG's image data
//                     is too short for its pixels even at deflate's largest ratio; a TIFF strip
//                     or tile lies past the end; OpenEXR's core library refuses the header
//                     (strictly: an attribute not of its type's size or layout, or not in the
//                     file; a chunk offset table not in the file; a tile of more than
//                     `max_pixels` pixels), the image is deep, or its compression is one this
//                     OpenEXR cannot decode (DWAA and DWAB before OpenEXR 3.1.8);
//   invalid_argument  a PNG or an OpenEXR part declares more than `max_pixels` pixels.
// Reads only the header (for PNG, the eight bytes that start each chunk; for TIFF, the first
// directory and its strip tables; for OpenEXR, the headers and offset tables).
void check_image_header(const std::string& path, std::uint64_t max_pixels);

}  // namespace pdsgen::io
