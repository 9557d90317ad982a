// Planning outputs (format, type, layout, slice names) and dispatching to the format writers.
#include "pdsgen/io/output.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include <fmt/format.h>

#include "image_writer.h"
#include "pdsgen/error.h"
#include "pdsgen/io/slice_counter.h"
#include "pdsgen/io/test_hold.h"
#include "pdsgen/mask.h"
#include "point_writers.h"

namespace pdsgen::io {
namespace {

// The rasterizers' per-row progress: only the test hold point (pdsgen/io/test_hold.h).
bool hold_per_row(double) {
  test_hold("rasterizing");
  return true;
}

[[noreturn]] void bad_output(const std::string& path, const std::string& why) {
  throw Error(ErrorCode::invalid_argument, "output", "'" + path + "': " + why);
}

// The slice counter of `path`'s file name; nullopt when it has none. A '%' in a directory is an
// ordinary character (only the file name takes a counter); in the file name a '%' that does not
// start a counter beside one, or a second counter, is an error: the name would be ambiguous.
std::optional<SliceCounter> find_counter(const std::string& path) {
  std::string error;
  const std::optional<SliceCounter> counter = find_slice_counter(path, error);
  if (!error.empty()) bad_output(path, error);
  return counter;
}

void check_image_tile(const SamplerParams& params) {
  for (int axis = 0; axis < params.dimension; ++axis) {
    const double extent = params.extent[axis];
    // Capped (pdsgen::kMaxImageSide) so that a typo (--tile 5120000) is a usage error, not an
    // allocation failure.
    if (extent != std::floor(extent) || extent < 1 || extent > kMaxImageSide) {
      throw Error(ErrorCode::invalid_argument, "tile",
                  fmt::format("image outputs need whole-number extents from 1 to {} (one pixel "
                              "per unit), got {}",
                              kMaxImageSide, tile_text(params)));
    }
  }
}

// The values of one channel of an image of `type`.
std::vector<float> channel_values(const OutputPlan& plan, const Pattern& pattern, int channel) {
  const SampleType type = *plan.type;
  const bool integer = type == SampleType::uint8 || type == SampleType::uint16;
  if (plan.mask == Mask::threshold) {
    const ThresholdMask& mask = pattern.masks[channel];
    const std::size_t n = mask.rank.size();
    std::vector<float> values(n);
    if (integer) {
      // Exact levels: level / max converts back to the level itself (OpenImageIO rounds).
      const std::uint32_t levels = type == SampleType::uint8 ? 256 : 65536;
      const double top = levels - 1;
      for (std::size_t i = 0; i < n; ++i) {
        values[i] = static_cast<float>(rank_level(mask.rank[i], n, levels) / top);
      }
    } else {
      for (std::size_t i = 0; i < n; ++i) {
        values[i] = static_cast<float>(rank_value(mask.rank[i], n));
      }
    }
    return values;
  }
  const PointSet& points = pattern.points[channel];
  switch (plan.mask) {
    case Mask::distance: {
      std::vector<float> values = rasterize_distance(points, hold_per_row, pattern.threads);
      if (integer) {
        for (float& v : values) v = static_cast<float>(std::min(1.0, v / pattern.radius));
      }
      return values;
    }
    case Mask::cells:
      return rasterize_cells(points, pattern.seeds[channel], hold_per_row, pattern.threads);
    default:
      return rasterize_dots(points, hold_per_row, pattern.threads);
  }
}

// The point list of `plan` (a point-list format), from the first point set.
void write_points(detail::FileWriter& file, const OutputPlan& plan, const Pattern& pattern,
                  const Provenance& provenance) {
  if (pattern.points.empty()) {
    throw Error(ErrorCode::invalid_argument, "mask", "a threshold mask has no point set to list");
  }
  const PointSet& points = pattern.points.front();
  switch (plan.format) {
    case Format::csv:
    case Format::txt:
      return detail::write_text_points(file, points, plan.format, plan.normalize);
    case Format::json:
      return detail::write_json_points(file, points, provenance, plan.normalize);
    case Format::ply:
      return detail::write_ply_points(file, points, provenance, *plan.type, plan.normalize);
    case Format::npy:
      return detail::write_npy_points(file, points, plan.normalize);
    case Format::exr:
    case Format::png:
    case Format::tiff:
      break;
  }
}

detail::Raster raster_of(const OutputPlan& plan, const Pattern& pattern) {
  detail::Raster raster;
  const PixelGrid grid =
      pattern.masks.empty() ? pixel_grid(pattern.points.front()) : pattern.masks.front().grid;
  raster.width = grid.size[0];
  raster.height = grid.size[1];
  raster.depth = grid.dimension == 3 ? grid.size[2] : 1;
  raster.channels = pattern.channels();
  const std::size_t n = grid.pixels();
  raster.values.resize(n * raster.channels);
  for (int c = 0; c < raster.channels; ++c) {
    const std::vector<float> values = channel_values(plan, pattern, c);
    for (std::size_t i = 0; i < n; ++i) raster.values[i * raster.channels + c] = values[i];
  }
  return raster;
}

// Bytes per sample of an image type (float when unset).
double sample_bytes(std::optional<SampleType> type) {
  switch (type.value_or(SampleType::float32)) {
    case SampleType::uint8:
      return 1;
    case SampleType::uint16:
    case SampleType::half:
      return 2;
    case SampleType::float32:
      return 4;
    case SampleType::float64:
      return 8;
  }
  return 8;
}

// Codec buffers (a few scanlines or tiles, zlib and EXR compression state).
constexpr double kImageWriterSlack = 16 << 20;

}  // namespace

double output_peak_bytes(const OutputPlan& plan, const SamplerParams& params, int channels,
                         double points) {
  if (!is_image(plan.format)) return 0;
  const double index = plan.mask == Mask::distance || plan.mask == Mask::cells
                           ? kNearestIndexBytesPerPoint * points
                           : 0;
  double pixels = 1;
  for (int axis = 0; axis < params.dimension; ++axis) pixels *= params.extent[axis];
  const double c = channels;
  const double raster = 4 * c * pixels + 4 * pixels;  // floats of every channel, one channel's
  const double atlas =
      params.dimension == 3 && plan.layout == VolumeLayout::atlas ? 4 * c * pixels : 0;
  // Slices are written one at a time; a 2D image or an atlas in one piece.
  const double written = params.dimension == 3 && plan.layout == VolumeLayout::slices
                             ? pixels / params.extent[2]
                             : pixels;
  // OpenImageIO converts through floats when the file's type is narrower.
  const double converted = std::max(4.0, sample_bytes(plan.type)) * c * written;
  return raster + index + atlas + converted + kImageWriterSlack;
}

OutputPlan plan_output(const std::string& path, const SamplerParams& params,
                       const OutputOptions& options) {
  OutputPlan plan;
  plan.path = path;
  if (plan.to_standard_output()) {
    // Standard output takes text: a binary or image stream would end up on a terminal.
    plan.format = options.stdout_format.value_or(Format::csv);
    if (is_image(plan.format) || plan.format == Format::ply || plan.format == Format::npy) {
      throw Error(
          ErrorCode::invalid_argument, "format",
          "standard output (-o -) takes csv, txt or json, not " + std::string(name(plan.format)));
    }
  } else {
    plan.format = format_from_path(path);
  }
  plan.type = resolve_type(plan.format, options.type);
  // A threshold mask's ranks need float in EXR: half keeps them distinct only below 2048 pixels.
  if (!options.type && options.mask == Mask::threshold && plan.format == Format::exr) {
    plan.type = SampleType::float32;
  }
  plan.mask = options.mask;
  plan.layout = options.layout;
  plan.normalize = options.normalize;

  if (!is_image(plan.format) && plan.mask == Mask::threshold) {
    throw Error(ErrorCode::invalid_argument, "mask",
                "'" + path + "': a threshold mask has no point set to list; write an image");
  }
  const std::optional<SliceCounter> counter = find_counter(path);
  if (!is_image(plan.format) || params.dimension == 2) {
    if (counter) {
      bad_output(path, is_image(plan.format)
                           ? "a slice counter needs a 3D pattern (--dim 3 or a WxHxD --tile)"
                           : "a slice counter applies only to images of a 3D pattern");
    }
    if (is_image(plan.format)) check_image_tile(params);
    plan.files = {plan.to_standard_output() ? path : literal_name(path)};
    return plan;
  }

  check_image_tile(params);
  if (plan.layout == VolumeLayout::atlas) {
    if (counter) bad_output(path, "--layout atlas writes one image; remove the slice counter");
    plan.files = {literal_name(path)};
    return plan;
  }
  if (!counter) {
    bad_output(path,
               "a 3D pattern needs a slice counter in the image name (such as vol_%03d.png) "
               "or --layout atlas");
  }
  const int depth = static_cast<int>(params.extent[2]);
  for (int z = 0; z < depth; ++z) plan.files.push_back(slice_name(path, *counter, z));
  return plan;
}

void write_output(const OutputPlan& plan, const Pattern& pattern, const Provenance& provenance,
                  StagedFiles& staging, const FileCallback& on_file) {
  auto stage = [&](std::size_t index) {
    if (on_file) on_file(index, plan.files[index]);
    return staging.stage(plan.files[index]);
  };
  const std::string& destination = plan.files.front();
  if (!is_image(plan.format)) {
    detail::FileWriter file(stage(0), destination);
    write_points(file, plan, pattern, provenance);
    return;
  }

  load_image_writer(destination);  // before anything is staged: loading can fail
  // Rasterizing a large image takes seconds: say which file it is for before, not after.
  if (on_file) on_file(0, plan.files.front());
  const detail::Raster raster = raster_of(plan, pattern);
  std::vector<std::pair<std::string, std::string>> extra{{"mask", std::string(name(plan.mask))}};
  if (raster.channels > 1) extra.emplace_back("channels", std::to_string(raster.channels));
  if (plan.mask == Mask::threshold) {
    // Where the mask holds its lattice Poisson-disk set: ranks below radius_level.
    extra.emplace_back("mask_radius", fmt::format("{}", pattern.masks.front().radius));
    extra.emplace_back("radius_level", std::to_string(pattern.masks.front().radius_level));
  }
  if (raster.depth == 1 && (pattern.masks.empty() ? pattern.points.front().dimension
                                                  : pattern.masks.front().grid.dimension) == 2) {
    const detail::ImageFile file{stage(0), destination, plan.format, *plan.type};
    detail::write_image_file(file, raster.width, raster.height, raster.channels,
                             raster.values.data(), provenance, extra);
  } else if (plan.layout == VolumeLayout::atlas) {
    int width = 0, height = 0, columns = 0;
    const std::vector<float> atlas = detail::atlas_of(raster, width, height, columns);
    extra.emplace_back("layout", "atlas");
    extra.emplace_back("atlas_columns", std::to_string(columns));
    extra.emplace_back("slices", std::to_string(raster.depth));
    const detail::ImageFile file{stage(0), destination, plan.format, *plan.type};
    detail::write_image_file(file, width, height, raster.channels, atlas.data(), provenance, extra);
  } else {
    extra.emplace_back("layout", "slices");
    extra.emplace_back("slices", std::to_string(raster.depth));
    extra.emplace_back("slice", "");
    for (int z = 0; z < raster.depth; ++z) {
      extra.back().second = std::to_string(z);
      const detail::ImageFile file{stage(z), plan.files[z], plan.format, *plan.type};
      detail::write_image_file(file, raster.width, raster.height, raster.channels, raster.slice(z),
                               provenance, extra);
    }
  }
}

void write_standard_output(const OutputPlan& plan, const Pattern& pattern,
                           const Provenance& provenance) {
  detail::FileWriter file{detail::FileWriter::StandardOutput{}};
  write_points(file, plan, pattern, provenance);
}

}  // namespace pdsgen::io
