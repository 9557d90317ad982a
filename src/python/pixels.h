// Mask values -> NumPy image arrays of the requested dtype, with the CLI's conversions: integer
// types hold round(value * max) clamped to [0, max] (as OpenImageIO writes them; distance maps
// are d / radius clamped to 1 first), threshold masks their exact levels, float16 the nearest
// half (ties to even, as NumPy and OpenEXR round).
#pragma once

#include <pybind11/numpy.h>

#include <cstdint>
#include <vector>

#include "pdsgen/mask.h"

namespace pdsgen::python {

namespace py = pybind11;

enum class PixelType { uint8, uint16, float16, float32, float64 };

// The dtype names accepted by dtype=, in PixelType order.
const std::vector<std::string>& pixel_type_names();
// Bytes per value.
double pixel_bytes(PixelType type);

// The array shape of an image on `grid` with `channels` channels: (H, W) or (D, H, W), with a
// last axis of `channels` when there are more than one.
std::vector<py::ssize_t> image_shape(const PixelGrid& grid, int channels);

// Interleaves the channels (each grid.pixels() values) into one array of `type`.
py::array image_from_values(const PixelGrid& grid, const std::vector<std::vector<float>>& channels,
                            PixelType type);
py::array image_from_ranks(const std::vector<ThresholdMask>& masks, PixelType type);

}  // namespace pdsgen::python
