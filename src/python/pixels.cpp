// Image arrays of every dtype (pixels.h).
#include "pixels.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "arrays.h"

namespace pdsgen::python {
namespace {

// IEEE binary16 bits of `value`, rounded to nearest, ties to even.
std::uint16_t half_bits(float value) {
  std::uint32_t f = 0;
  std::memcpy(&f, &value, sizeof f);
  const std::uint32_t sign = (f >> 16) & 0x8000u;
  const std::uint32_t abs = f & 0x7fffffffu;
  if (abs >= 0x7f800000u) {  // inf or NaN (a quiet NaN keeps a payload bit)
    return static_cast<std::uint16_t>(sign | 0x7c00u | (abs > 0x7f800000u ? 0x200u : 0u));
  }
  if (abs >= 0x477ff000u) return static_cast<std::uint16_t>(sign | 0x7c00u);  // rounds to inf
  if (abs < 0x38800000u) {  // subnormal half (or zero): the value in units of 2^-24
    const float magnitude = std::fabs(value) * 16777216.0f;  // exact: a power of two
    const float rounded = std::nearbyint(magnitude);         // ties to even (default mode)
    return static_cast<std::uint16_t>(sign | static_cast<std::uint32_t>(rounded));
  }
  // Normal: drop 13 mantissa bits with round-to-nearest-even; a carry may bump the exponent.
  const std::uint32_t rebased = abs - 0x38000000u;
  const std::uint32_t rounded = rebased + 0xfffu + ((rebased >> 13) & 1u);
  return static_cast<std::uint16_t>(sign | (rounded >> 13));
}

// OpenImageIO's conversion: the product in float, rounded half away from zero, then clamped.
template <typename Integer>
Integer scaled(float value) {
  constexpr float top = static_cast<float>(static_cast<Integer>(-1));
  return static_cast<Integer>(std::clamp(std::round(value * top), 0.0f, top));
}

template <typename T, typename Convert>
py::array interleave(const PixelGrid& grid, std::size_t channels, py::dtype dtype,
                     Convert&& convert) {
  const std::size_t n = grid.pixels();
  std::vector<T> out(n * channels);
  for (std::size_t c = 0; c < channels; ++c) {
    for (std::size_t i = 0; i < n; ++i) out[i * channels + c] = convert(c, i);
  }
  return hand_over(std::move(out), image_shape(grid, static_cast<int>(channels)), dtype);
}

}  // namespace

const std::vector<std::string>& pixel_type_names() {
  static const std::vector<std::string> names{"uint8", "uint16", "float16", "float32", "float64"};
  return names;
}

double pixel_bytes(PixelType type) {
  switch (type) {
    case PixelType::uint8:
      return 1;
    case PixelType::uint16:
    case PixelType::float16:
      return 2;
    case PixelType::float32:
      return 4;
    case PixelType::float64:
      return 8;
  }
  return 8;
}

std::vector<py::ssize_t> image_shape(const PixelGrid& grid, int channels) {
  std::vector<py::ssize_t> shape;
  if (grid.dimension == 3) shape.push_back(grid.size[2]);
  shape.push_back(grid.size[1]);
  shape.push_back(grid.size[0]);
  if (channels > 1) shape.push_back(channels);
  return shape;
}

py::array image_from_values(const PixelGrid& grid, const std::vector<std::vector<float>>& channels,
                            PixelType type) {
  const std::size_t c = channels.size();
  const auto value = [&](std::size_t channel, std::size_t i) { return channels[channel][i]; };
  switch (type) {
    case PixelType::uint8:
      return interleave<std::uint8_t>(grid, c, py::dtype::of<std::uint8_t>(), [&](auto k, auto i) {
        return scaled<std::uint8_t>(value(k, i));
      });
    case PixelType::uint16:
      return interleave<std::uint16_t>(
          grid, c, py::dtype::of<std::uint16_t>(),
          [&](auto k, auto i) { return scaled<std::uint16_t>(value(k, i)); });
    case PixelType::float16:
      return interleave<std::uint16_t>(grid, c, py::dtype("float16"),
                                       [&](auto k, auto i) { return half_bits(value(k, i)); });
    case PixelType::float32:
      return interleave<float>(grid, c, py::dtype::of<float>(), value);
    case PixelType::float64:
      return interleave<double>(grid, c, py::dtype::of<double>(), value);
  }
  return {};
}

py::array image_from_ranks(const std::vector<ThresholdMask>& masks, PixelType type) {
  const PixelGrid& grid = masks.front().grid;
  const std::size_t n = grid.pixels();
  const std::size_t c = masks.size();
  const auto rank = [&](std::size_t channel, std::size_t i) { return masks[channel].rank[i]; };
  switch (type) {
    case PixelType::uint8:
      return interleave<std::uint8_t>(grid, c, py::dtype::of<std::uint8_t>(), [&](auto k, auto i) {
        return static_cast<std::uint8_t>(rank_level(rank(k, i), n, 256));
      });
    case PixelType::uint16:
      return interleave<std::uint16_t>(
          grid, c, py::dtype::of<std::uint16_t>(), [&](auto k, auto i) {
            return static_cast<std::uint16_t>(rank_level(rank(k, i), n, 65536));
          });
    case PixelType::float16:
      return interleave<std::uint16_t>(grid, c, py::dtype("float16"), [&](auto k, auto i) {
        return half_bits(static_cast<float>(rank_value(rank(k, i), n)));
      });
    case PixelType::float32:
      return interleave<float>(grid, c, py::dtype::of<float>(), [&](auto k, auto i) {
        return static_cast<float>(rank_value(rank(k, i), n));
      });
    case PixelType::float64:
      return interleave<double>(grid, c, py::dtype::of<double>(),
                                [&](auto k, auto i) { return rank_value(rank(k, i), n); });
  }
  return {};
}

}  // namespace pdsgen::python
