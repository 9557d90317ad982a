// The Python module's variable density: density= or radius_map= (a NumPy array), radius_max=
// and conflict=, read into SamplerParams::spacing and ::conflict as the CLI reads --density,
// --radius-map, --radius-max and --conflict (the values checked by the same code).
#pragma once

#include <pybind11/pybind11.h>

#include "pdsgen/sampler.h"

namespace pdsgen::python {

namespace py = pybind11;

// Sets params.spacing (left null when density and radius_map are both None) and
// params.conflict; params.dimension and params.radius must be set. The map is a float32 or
// float64 array of shape (H, W) for a 2D tile or (D, H, W) for a 3D one, row 0 at y = 0
// (as mask() returns images), converted to C-ordered float32. TypeError or ValueError naming
// the argument otherwise.
void read_spacing(py::handle density, py::handle radius_map, py::handle radius_max,
                  py::handle conflict, SamplerParams& params);

// params.validate(), an error of the map naming density or radius_map (raised as Python's).
void validate_with_spacing(const SamplerParams& params);

}  // namespace pdsgen::python
