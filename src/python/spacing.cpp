// density=, radius_map=, radius_max= and conflict= (spacing.h).
#include "spacing.h"

#include <pybind11/numpy.h>

#include <cmath>
#include <memory>
#include <string>

#include "arguments.h"
#include "spacing_map.h"

namespace pdsgen::python {

void read_spacing(py::handle density, py::handle radius_map, py::handle radius_max,
                  py::handle conflict, SamplerParams& params) {
  const bool has_density = !density.is_none(), has_radius_map = !radius_map.is_none();
  if (has_density && has_radius_map) {
    raise_value_error("density: cannot be combined with radius_map (one map per call)");
  }
  params.conflict = static_cast<ConflictRule>(read_choice(conflict, "conflict", {"max", "sum"}));
  if (!has_density && !has_radius_map) {
    if (!radius_max.is_none()) raise_value_error("radius_max: applies with density or radius_map");
    // 'max', the default, means nothing without a map.
    if (params.conflict != ConflictRule::max) {
      raise_value_error("conflict: applies with density or radius_map");
    }
    return;
  }
  const SpacingKind kind = has_density ? SpacingKind::density : SpacingKind::radius;
  const char* const name = has_density ? "density" : "radius_map";
  const py::handle array = has_density ? density : radius_map;

  // Only float arrays: an integer image's scale (255? 65535?) is the caller's to decide.
  if (!py::isinstance<py::array>(array)) {
    raise_type_error(std::string(name) + ": expected a NumPy array of float32 or float64, got " +
                     std::string(py::str(py::type::handle_of(array).attr("__name__"))));
  }
  const auto given = py::reinterpret_borrow<py::array>(array);
  const char type = given.dtype().kind();
  if (type != 'f' || (given.itemsize() != 4 && given.itemsize() != 8)) {
    raise_type_error(std::string(name) + ": expected a float32 or float64 array, got " +
                     std::string(py::str(given.dtype())) +
                     " (divide an 8-bit image by 255.0 for densities in [0, 1])");
  }
  const int d = params.dimension;
  if (given.ndim() != d) {
    raise_value_error(std::string(name) + ": a " + std::to_string(d) + "D tile needs a " +
                      (d == 2 ? "2D (H, W)" : "3D (D, H, W)") + " array, got " +
                      std::to_string(given.ndim()) + " dimensions");
  }
  auto map = std::make_shared<SpacingMap>();
  map->kind = kind;
  for (int axis = 0; axis < d; ++axis) {
    const py::ssize_t extent = given.shape(d - 1 - axis);  // (D, H, W): x is the last axis
    if (extent < 1) raise_value_error(std::string(name) + ": the array is empty");
    map->size[axis] = static_cast<std::size_t>(extent);
  }
  // The float32 copy, and a converted one on the way (float64 or not C-ordered).
  const double bytes = 8.0 * static_cast<double>(given.size());
  if (bytes > static_cast<double>(params.max_memory_bytes)) {
    raise_error(Error(ErrorCode::resource_limit, "max_memory_bytes",
                      std::string(name) + ": a map of " + std::to_string(given.size()) +
                          " values needs more than max_memory"));
  }
  const auto values = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(given);
  if (!values) throw py::error_already_set();
  map->values.assign(values.data(), values.data() + values.size());
  if (!radius_max.is_none()) {
    map->radius_max = read_real(radius_max, "radius_max");
    if (!(std::isfinite(map->radius_max) && map->radius_max > 0)) {
      raise_value_error("radius_max: must be a finite number above 0");
    }
    if (kind == SpacingKind::density && map->radius_max < params.radius) {
      raise_value_error("radius_max: below radius (the radius where the density is 1)");
    }
  }
  try {
    cli::check_spacing_values(*map, d, params.radius, name, "", true);
  } catch (const Error& error) {
    raise_error(error);
  }
  params.spacing = std::move(map);
}

void validate_with_spacing(const SamplerParams& params) {
  try {
    params.validate();
  } catch (const Error& error) {
    if (error.field() != "spacing" || !params.spacing) raise_error(error);
    std::string message = error.what();
    if (message.rfind("spacing: ", 0) == 0) message.erase(0, 9);
    raise_error(Error(error.code(), cli::map_field(params.spacing->kind), message));
  }
}

}  // namespace pdsgen::python
