// Writing a point set to the files named by the user: the plan (format, type, layout, the
// names of 3D slices), made before sampling, and the writing itself, through StagedFiles.
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "pdsgen/io/formats.h"
#include "pdsgen/io/provenance.h"
#include "pdsgen/io/staged_files.h"
#include "pdsgen/mask.h"
#include "pdsgen/sampler.h"

namespace pdsgen::io {

// What the user asked for beyond the file name. Fields that do not apply to a format are ignored
// (a mask for a point list, a layout for a 2D pattern).
struct OutputOptions {
  std::optional<SampleType> type;  // nullopt: the format's default
  Mask mask = Mask::dots;
  VolumeLayout layout = VolumeLayout::slices;
  bool normalize = false;  // point lists: coordinates divided by the tile extents, in [0, 1)
  // The format of `-o -` (standard output): csv, txt or json; nullopt: csv.
  std::optional<Format> stdout_format;
};

// The path that names standard output.
inline constexpr const char* kStandardOutputPath = "-";

// One output, checked and resolved.
struct OutputPlan {
  std::string path;  // as given; may hold a slice counter
  Format format = Format::csv;
  std::optional<SampleType> type;  // resolved; nullopt for exact-double formats
  Mask mask = Mask::dots;
  VolumeLayout layout = VolumeLayout::slices;
  bool normalize = false;
  std::vector<std::string> files;  // the files it will write (one, or one per slice)

  bool to_standard_output() const { return path == kStandardOutputPath; }
};

// Checks a path against the pattern's shape and resolves everything the writer needs. Throws
// pdsgen::Error(invalid_argument) with field "output", "type", "layout" or "mask" for an unknown
// extension, a type the format cannot hold, an image of a non-integer tile, a 3D image with
// neither a slice counter nor the atlas layout, a point list of a threshold mask (which has no
// point set), and the like.
OutputPlan plan_output(const std::string& path, const SamplerParams& params,
                       const OutputOptions& options);

// What a run produced, for every output: one entry per image channel (--channels), either point
// sets (sampled, or read with --input) or, for --mask threshold, dither masks. Point lists are
// written from the first point set.
struct Pattern {
  std::vector<PointSet> points;
  std::vector<ThresholdMask> masks;
  // The seed of each channel: cells masks derive their per-point values from it.
  std::vector<std::uint64_t> seeds;
  // Distance masks in integer types hold d / radius, clamped to 1.
  double radius = 4.0;
  // Threads for the rasterizers (the images are the same for any count).
  int threads = 1;

  int channels() const { return static_cast<int>(masks.empty() ? points.size() : masks.size()); }
};

// The most heap bytes write_output() holds at once for `plan`, besides the pattern itself:
// for images every channel's raster, one channel's values, the nearest-point index of distance
// and cells masks (for `points` points a channel), an atlas copy and the converted copy
// OpenImageIO may make (at most the whole image in the file's type), plus a fixed slack for
// its codecs; 0 for point lists, which stream through a buffer. A double: no overflow.
double output_peak_bytes(const OutputPlan& plan, const SamplerParams& params, int channels,
                         double points);

// Called before each file is written, with its index among plan.files, for progress reports;
// for images also once before the rasterizing (index 0), which can take longer than the write.
using FileCallback = std::function<void(std::size_t index, const std::string& file)>;

// Loads the image module that encodes images (src/io/image_module.h) unless it is loaded: the
// image libraries cost most of a run's start-up, so only runs that write images load them.
// write_output() calls it before staging an image; run() calls it before sampling, so that a
// missing module costs no work. Throws pdsgen::Error(io, "output") "cannot write 'DESTINATION':
// REASON" when the module cannot be loaded.
void load_image_writer(const std::string& destination);

// Writes one planned output into `staging` (nothing is visible until staging.commit()).
// Throws pdsgen::Error(io) when a file cannot be written. Not for `-o -`.
void write_output(const OutputPlan& plan, const Pattern& pattern, const Provenance& provenance,
                  StagedFiles& staging, const FileCallback& on_file = {});

// Writes the point list of `-o -` to standard output. Throws pdsgen::Error(io) ("cannot write
// standard output: REASON") when it does not all get there.
void write_standard_output(const OutputPlan& plan, const Pattern& pattern,
                           const Provenance& provenance);

}  // namespace pdsgen::io
