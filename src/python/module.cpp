// The Python module `pdsgen`: sample(), mask() and rasterize() over the core library, with the
// command line's defaults and rules, returning NumPy arrays that own the library's buffers.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <cmath>
#include <string>
#include <vector>

#include "arguments.h"
#include "arrays.h"
#include "docstrings.h"
#include "job_memory.h"
#include "long_call.h"
#include "options.h"
#include "pdsgen/describe_bytes.h"
#include "pdsgen/io/output.h"
#include "pdsgen/mask.h"
#include "pdsgen/sampler.h"
#include "pdsgen/version.h"
#include "pixels.h"
#include "spacing.h"

namespace pdsgen::python {
namespace {

const std::vector<std::string> kBoundaries{"periodic", "bounded"};
// In io::Mask order.
const std::vector<std::string> kKinds{"dots", "distance", "cells", "threshold"};

SamplerParams pattern_params(py::handle tile, py::handle dim, py::handle radius, py::handle seed,
                             py::handle boundary, py::handle max_memory, py::handle threads) {
  SamplerParams params;
  read_tile(tile, dim, params);
  params.radius = read_real(radius, "radius");
  params.seed = read_unsigned(seed, "seed");
  params.boundary = static_cast<Boundary>(read_choice(boundary, "boundary", kBoundaries));
  params.max_memory_bytes = read_max_memory(max_memory);
  params.threads = read_threads(threads);
  return params;
}

// Refuses a call whose estimated peak (the CLI's job estimate for writing the same image in one
// piece) is over max_memory, before anything is allocated.
void check_budget(double bytes, std::uint64_t limit) {
  if (bytes <= static_cast<double>(limit)) return;
  PyErr_SetString(
      PyExc_MemoryError,
      ("max_memory: the call needs " + std::string(bytes < 1e300 ? "about " : "") +
       describe_bytes(bytes) + ", over the limit of " + describe_bytes(static_cast<double>(limit)) +
       " (a smaller tile, fewer channels or a larger max_memory)")
          .c_str());
  throw py::error_already_set();
}

// The plan of an image of the whole pattern in one piece (a 3D one as an atlas, whose estimate
// includes a second copy: conservative for one array).
io::OutputPlan image_plan(io::Mask mask, PixelType type, int dimension) {
  io::OutputPlan plan;
  plan.format = io::Format::exr;
  plan.type = static_cast<io::SampleType>(type);  // the same order
  plan.mask = mask;
  plan.layout = dimension == 3 ? io::VolumeLayout::atlas : io::VolumeLayout::slices;
  return plan;
}

PixelGrid grid_of(const SamplerParams& params) {
  PointSet box;
  box.dimension = params.dimension;
  box.extent = params.extent;
  return pixel_grid(box);
}

std::vector<float> rasterize_kind(const PointSet& points, io::Mask kind, std::uint64_t seed,
                                  PixelType type, double radius, const ProgressCallback& progress,
                                  int threads) {
  switch (kind) {
    case io::Mask::distance: {
      std::vector<float> values = rasterize_distance(points, progress, threads);
      // Integer types hold d / R clamped to 1, as the CLI's images do.
      if (type == PixelType::uint8 || type == PixelType::uint16) {
        for (float& v : values) v = static_cast<float>(std::min(1.0, v / radius));
      }
      return values;
    }
    case io::Mask::cells:
      return rasterize_cells(points, seed, progress, threads);
    default:
      return rasterize_dots(points, progress, threads);
  }
}

py::object sample(py::handle tile, py::handle radius, py::handle dim, py::handle seed,
                  py::handle boundary, py::handle time, py::handle count, py::handle normalize,
                  py::handle return_times, py::handle max_memory, py::handle progress,
                  py::handle threads, py::handle density, py::handle radius_map,
                  py::handle radius_max, py::handle conflict, py::handle return_radii) {
  SamplerParams params = pattern_params(tile, dim, radius, seed, boundary, max_memory, threads);
  read_stop(time, count, params);
  const bool divide = read_bool(normalize, "normalize");
  const bool with_times = read_bool(return_times, "return_times");
  const bool with_radii = read_bool(return_radii, "return_radii");
  read_spacing(density, radius_map, radius_max, conflict, params);
  if (with_radii && !params.spacing) {
    raise_value_error("return_radii: applies with density or radius_map");
  }
  if (params.spacing) validate_with_spacing(params);
  LongCall call(progress);
  PointSet points = call.run([&] {
    params.validate();
    return pdsgen::sample(params, {nullptr, call.callback()});
  });
  call.finish();
  const auto n = static_cast<py::ssize_t>(points.size());
  if (divide) {
    for (std::size_t i = 0; i < points.positions.size(); ++i) {
      points.positions[i] /= points.extent[i % points.dimension];
    }
  }
  py::array positions = hand_over(std::move(points.positions), {n, points.dimension});
  if (!with_times && !with_radii) return std::move(positions);
  py::tuple result(1 + with_times + with_radii);
  result[0] = positions;
  if (with_times) result[1] = hand_over(std::move(points.times), {n});
  if (with_radii) result[with_times ? 2 : 1] = hand_over(std::move(points.radii), {n});
  return std::move(result);
}

py::array mask(py::handle kind_name, py::handle tile, py::handle radius, py::handle dim,
               py::handle seed, py::handle channels_arg, py::handle dtype, py::handle boundary,
               py::handle time, py::handle count, py::handle max_memory, py::handle progress,
               py::handle threads, py::handle density, py::handle radius_map, py::handle radius_max,
               py::handle conflict) {
  const auto kind = static_cast<io::Mask>(read_choice(kind_name, "kind", kKinds));
  const bool threshold = kind == io::Mask::threshold;
  const py::object default_radius = threshold ? py::float_(0.0) : py::float_(4.0);
  SamplerParams params =
      pattern_params(tile, dim, radius.is_none() ? py::handle(default_radius) : radius, seed,
                     boundary, max_memory, threads);
  read_stop(time, count, params);
  const auto type = static_cast<PixelType>(read_choice(dtype, "dtype", pixel_type_names()));
  const std::uint64_t channels = read_unsigned(channels_arg, "channels");
  if (channels < 1 || channels > 4) raise_value_error("channels: must be 1 to 4");
  if (threshold && params.stop != StopRule::saturation) {
    raise_value_error(std::string(params.stop == StopRule::time ? "time" : "count") +
                      ": a threshold mask ranks every pixel; time and count do not apply");
  }
  if (threshold && params.boundary != Boundary::periodic) {
    raise_value_error("boundary: threshold masks are always periodic");
  }
  read_spacing(density, radius_map, radius_max, conflict, params);
  if (threshold && params.spacing) {
    raise_value_error(std::string(density.is_none() ? "radius_map" : "density") +
                      ": does not apply to threshold masks");
  }
  LongCall call(progress);
  cli::Options job;  // for the CLI's memory estimate of the same job
  job.mask = kind;
  job.channels = static_cast<int>(channels);
  job.outputs.push_back(image_plan(kind, type, params.dimension));
  ThresholdParams mask_params;
  PixelGrid grid;
  try {
    grid = grid_of(params);
    if (threshold) {
      mask_params.dimension = params.dimension;
      mask_params.size = grid.size;
      mask_params.radius = params.radius;
      mask_params.threads = params.threads;
      mask_params.validate();
    } else if (!params.spacing) {
      params.validate();
    }
  } catch (const Error& error) {
    raise_error(error);
  }
  if (params.spacing) validate_with_spacing(params);
  job.sampler = params;
  job.threshold = mask_params;
  check_budget(cli::job_memory(job).bytes, params.max_memory_bytes);

  const ProgressCallback progress_callback = call.callback();
  int channel = 0;
  const ProgressCallback overall = [&](double fraction) {
    return progress_callback((channel + fraction) / static_cast<double>(channels));
  };
  if (threshold) {
    std::vector<ThresholdMask> masks = call.run([&] {
      std::vector<ThresholdMask> out;
      for (channel = 0; channel < static_cast<int>(channels); ++channel) {
        ThresholdParams p = mask_params;
        p.seed = cli::channel_seed(params.seed, channel);
        out.push_back(threshold_mask(p, overall));
      }
      return out;
    });
    call.finish();
    return image_from_ranks(masks, type);
  }
  std::vector<std::vector<float>> values = call.run([&] {
    std::vector<std::vector<float>> out;
    for (channel = 0; channel < static_cast<int>(channels); ++channel) {
      SamplerParams p = params;
      p.seed = cli::channel_seed(params.seed, channel);
      // Sampling takes the first half of a channel's share of the progress, rasterizing the
      // second, so the fraction never goes back.
      const ProgressCallback sampling = [&](double f) { return overall(0.5 * f); };
      const ProgressCallback rasterizing = [&](double f) { return overall(0.5 + 0.5 * f); };
      out.push_back(rasterize_kind(pdsgen::sample(p, {nullptr, sampling}), kind, p.seed, type,
                                   params.radius, rasterizing, params.threads));
    }
    return out;
  });
  call.finish();
  return image_from_values(grid, values, type);
}

using Doubles = py::array_t<double, py::array::c_style | py::array::forcecast>;

// `array` as C-ordered doubles of shape (N, d).
Doubles point_array(py::handle array, const SamplerParams& params) {
  Doubles values = Doubles::ensure(array);
  if (!values) {
    PyErr_Clear();
    raise_type_error("points: expected an (N, " + std::to_string(params.dimension) +
                     ") array of numbers");
  }
  if (values.ndim() != 2 || values.shape(1) != params.dimension) {
    std::string shape;
    for (py::ssize_t i = 0; i < values.ndim(); ++i) {
      shape += (i ? ", " : "") + std::to_string(values.shape(i));
    }
    raise_value_error("points: expected shape (N, " + std::to_string(params.dimension) +
                      ") for a tile of " + std::to_string(params.dimension) + " extents, got (" +
                      shape + ")");
  }
  return values;
}

// The points of `values`, checked against the tile as --input checks a file's.
PointSet points_of(const Doubles& values, const SamplerParams& params) {
  PointSet points;
  points.dimension = params.dimension;
  points.extent = params.extent;
  points.radius = params.radius;
  points.boundary = params.boundary;
  const std::size_t n = static_cast<std::size_t>(values.shape(0));
  points.positions.assign(values.data(), values.data() + n * params.dimension);
  points.times.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (int axis = 0; axis < params.dimension; ++axis) {
      const double v = points.positions[i * params.dimension + axis];
      if (!(v >= 0 && v < params.extent[axis])) {
        raise_value_error("points[" + std::to_string(i) + "]: " + "xyz"[axis] + " = " +
                          std::string(py::repr(py::float_(v))) + " is outside the tile [0, " +
                          std::string(py::repr(py::float_(params.extent[axis]))) + ")");
      }
    }
  }
  return points;
}

py::array rasterize(py::handle points_arg, py::handle tile, py::handle kind_name, py::handle radius,
                    py::handle seed, py::handle channels_arg, py::handle dtype, py::handle boundary,
                    py::handle max_memory, py::handle threads) {
  const auto kind = static_cast<io::Mask>(read_choice(kind_name, "kind", kKinds));
  if (kind == io::Mask::threshold) {
    raise_value_error(
        "kind: a threshold mask ranks pixels, not given points; use "
        "pdsgen.mask('threshold')");
  }
  SamplerParams params =
      pattern_params(tile, py::none(), radius, seed, boundary, max_memory, threads);
  if (!(std::isfinite(params.radius) && params.radius > 0)) {
    raise_value_error("radius: must be a finite number above 0");
  }
  const auto type = static_cast<PixelType>(read_choice(dtype, "dtype", pixel_type_names()));
  const std::uint64_t channels = read_unsigned(channels_arg, "channels");
  if (channels < 1 || channels > 4) raise_value_error("channels: must be 1 to 4");
  if (channels > 1 && kind != io::Mask::cells) {
    raise_value_error("channels: every channel would hold the same " +
                      kKinds[static_cast<std::size_t>(kind)] +
                      " pattern of the given points; only kind='cells' gives independent "
                      "channels");
  }
  PixelGrid grid;
  try {
    grid = grid_of(params);
  } catch (const Error& error) {
    raise_error(error);
  }
  const Doubles array = point_array(points_arg, params);
  const double n = static_cast<double>(array.shape(0));
  const double input_bytes = n * params.dimension * 2 * sizeof(double);  // positions, times
  check_budget(input_bytes + io::output_peak_bytes(image_plan(kind, type, params.dimension), params,
                                                   static_cast<int>(channels), n),
               params.max_memory_bytes);
  const PointSet points = points_of(array, params);
  LongCall call{py::none()};
  const ProgressCallback check = call.callback();
  std::vector<std::vector<float>> values = call.run([&] {
    std::vector<std::vector<float>> out;
    for (int c = 0; c < static_cast<int>(channels); ++c) {
      out.push_back(rasterize_kind(points, kind, cli::channel_seed(params.seed, c), type,
                                   params.radius, check, params.threads));
    }
    return out;
  });
  return image_from_values(grid, values, type);
}

}  // namespace
}  // namespace pdsgen::python

PYBIND11_MODULE(pdsgen, m) {
  namespace py = pybind11;
  using namespace pdsgen::python;
  // The docstrings give the signatures in Python terms (pybind11's would show py::handle).
  py::options options;
  options.disable_function_signatures();
  m.doc() = kModuleDoc;
  m.attr("__version__") = PDSGEN_VERSION_STRING;
  m.def("sample", &sample, kSampleDoc, py::arg("tile") = 512, py::arg("radius") = 4.0,
        py::kw_only(), py::arg("dim") = py::none(), py::arg("seed") = 1,
        py::arg("boundary") = "periodic", py::arg("time") = py::none(),
        py::arg("count") = py::none(), py::arg("normalize") = false,
        py::arg("return_times") = false, py::arg("max_memory") = std::uint64_t{8} << 30,
        py::arg("progress") = py::none(), py::arg("threads") = py::none(),
        py::arg("density") = py::none(), py::arg("radius_map") = py::none(),
        py::arg("radius_max") = py::none(), py::arg("conflict") = "max",
        py::arg("return_radii") = false);
  m.def("mask", &mask, kMaskDoc, py::arg("kind") = "dots", py::arg("tile") = 512,
        py::arg("radius") = py::none(), py::kw_only(), py::arg("dim") = py::none(),
        py::arg("seed") = 1, py::arg("channels") = 1, py::arg("dtype") = "float32",
        py::arg("boundary") = "periodic", py::arg("time") = py::none(),
        py::arg("count") = py::none(), py::arg("max_memory") = std::uint64_t{8} << 30,
        py::arg("progress") = py::none(), py::arg("threads") = py::none(),
        py::arg("density") = py::none(), py::arg("radius_map") = py::none(),
        py::arg("radius_max") = py::none(), py::arg("conflict") = "max");
  m.def("rasterize", &rasterize, kRasterizeDoc, py::arg("points"), py::arg("tile"),
        py::arg("kind") = "dots", py::kw_only(), py::arg("radius") = 4.0, py::arg("seed") = 1,
        py::arg("channels") = 1, py::arg("dtype") = "float32", py::arg("boundary") = "periodic",
        py::arg("max_memory") = std::uint64_t{8} << 30, py::arg("threads") = py::none());
}
