// Python arguments -> pdsgen parameters, with the errors a Python user expects: TypeError for a
// value of the wrong kind and ValueError for one out of range, each naming the keyword argument.
#pragma once

#include <pybind11/pybind11.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "pdsgen/error.h"
#include "pdsgen/sampler.h"

namespace pdsgen::python {

namespace py = pybind11;

// "tile": a positive number (a square, or a cube with dim=3) or a sequence of 2 or 3 of them.
// Sets params.dimension and params.extent; `dim` is None, 2 or 3.
void read_tile(py::handle tile, py::handle dim, SamplerParams& params);

// A real number (int or float, not bool or str).
double read_real(py::handle value, const char* name);

// An integer from 0 to 2**64 - 1 (int or NumPy integer; `whole_floats` also takes 1e6).
std::uint64_t read_unsigned(py::handle value, const char* name, bool whole_floats = false);

// One of `names` (a str), returned as its index.
std::size_t read_choice(py::handle value, const char* name, const std::vector<std::string>& names);

bool read_bool(py::handle value, const char* name);

// The stop rule from time= and count= (None for both: saturation).
void read_stop(py::handle time, py::handle count, SamplerParams& params);

// max_memory=: bytes as an int (or a whole float such as 8e9), at least 1.
std::uint64_t read_max_memory(py::handle value);

// threads=: None (the machine's hardware threads) or 1 to kMaxThreads.
int read_threads(py::handle value);

// A Python exception for a library error: ValueError (invalid or unsatisfiable arguments),
// MemoryError (over max_memory), RuntimeError otherwise; the message names the keyword
// argument ("tile[1]: ...", "max_memory: ...").
[[noreturn]] void raise_error(const Error& error);

[[noreturn]] void raise_value_error(const std::string& message);
[[noreturn]] void raise_type_error(const std::string& message);

}  // namespace pdsgen::python
