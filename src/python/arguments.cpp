// Argument conversion and error translation for the Python module (arguments.h).
#include "arguments.h"

#include <cmath>

namespace pdsgen::python {
namespace {

std::string type_name(py::handle value) {
  return py::str(py::type::handle_of(value).attr("__name__"));
}

bool is_text(py::handle value) {
  return PyUnicode_Check(value.ptr()) || PyBytes_Check(value.ptr());
}

// The keyword argument behind a library field.
std::string argument_for_field(const std::string& field) {
  if (field.rfind("extent[", 0) == 0) return "tile[" + field.substr(7);
  if (field == "extent" || field == "dimension" || field.rfind("size", 0) == 0) return "tile";
  if (field == "max_memory_bytes") return "max_memory";
  return field;
}

}  // namespace

void raise_value_error(const std::string& message) {
  throw py::value_error(message);
}

void raise_type_error(const std::string& message) {
  throw py::type_error(message);
}

double read_real(py::handle value, const char* name) {
  if (PyBool_Check(value.ptr()) || is_text(value) || value.is_none()) {
    raise_type_error(std::string(name) + ": expected a number, got " + type_name(value));
  }
  const double real = PyFloat_AsDouble(value.ptr());
  if (real == -1.0 && PyErr_Occurred()) {
    PyErr_Clear();
    raise_type_error(std::string(name) + ": expected a number, got " + type_name(value));
  }
  return real;
}

std::uint64_t read_unsigned(py::handle value, const char* name, bool whole_floats) {
  const std::string range = std::string(name) + ": must be a whole number from 0 to 2**64 - 1";
  if (PyBool_Check(value.ptr()) || is_text(value) || value.is_none()) {
    raise_type_error(std::string(name) + ": expected an integer, got " + type_name(value));
  }
  if (whole_floats && PyFloat_Check(value.ptr())) {
    const double real = PyFloat_AsDouble(value.ptr());
    if (!(real >= 0 && real < 18446744073709551616.0 && real == std::floor(real))) {
      raise_value_error(range + ", got " + std::string(py::repr(value)));
    }
    return static_cast<std::uint64_t>(real);
  }
  if (!PyIndex_Check(value.ptr())) {
    raise_type_error(std::string(name) + ": expected an integer, got " + type_name(value));
  }
  const py::object index = py::reinterpret_steal<py::object>(PyNumber_Index(value.ptr()));
  if (!index) throw py::error_already_set();
  const unsigned long long result = PyLong_AsUnsignedLongLong(index.ptr());
  if (result == static_cast<unsigned long long>(-1) && PyErr_Occurred()) {
    PyErr_Clear();
    raise_value_error(range + ", got " + std::string(py::repr(value)));
  }
  return result;
}

std::size_t read_choice(py::handle value, const char* name, const std::vector<std::string>& names) {
  std::string list;
  for (const std::string& n : names) list += (list.empty() ? "'" : ", '") + n + "'";
  if (!PyUnicode_Check(value.ptr())) {
    raise_type_error(std::string(name) + ": expected one of " + list + ", got " + type_name(value));
  }
  const std::string text = py::str(value);
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == text) return i;
  }
  raise_value_error(std::string(name) + ": '" + text + "' is not one of " + list);
}

bool read_bool(py::handle value, const char* name) {
  if (!PyBool_Check(value.ptr())) {
    raise_type_error(std::string(name) + ": expected True or False, got " + type_name(value));
  }
  return value.ptr() == Py_True;
}

void read_tile(py::handle tile, py::handle dim, SamplerParams& params) {
  int dimension = 0;
  if (!dim.is_none()) {
    const std::uint64_t d = read_unsigned(dim, "dim");
    if (d != 2 && d != 3) raise_value_error("dim: must be 2 or 3, got " + std::to_string(d));
    dimension = static_cast<int>(d);
  }
  std::vector<double> extents;
  if (PySequence_Check(tile.ptr()) && !is_text(tile)) {
    const py::sequence items = py::reinterpret_borrow<py::sequence>(tile);
    if (items.size() != 2 && items.size() != 3) {
      raise_value_error("tile: expected N, (W, H) or (W, H, D), got " +
                        std::to_string(items.size()) + " extents");
    }
    for (std::size_t i = 0; i < items.size(); ++i) {
      extents.push_back(read_real(items[i], ("tile[" + std::to_string(i) + "]").c_str()));
    }
    if (dimension != 0 && dimension != static_cast<int>(extents.size())) {
      raise_value_error("dim: " + std::to_string(dimension) + " conflicts with the " +
                        std::to_string(extents.size()) + " extents of tile");
    }
    dimension = static_cast<int>(extents.size());
  } else {
    extents.push_back(read_real(tile, "tile"));
    if (dimension == 0) dimension = 2;
  }
  params.dimension = dimension;
  for (int axis = 0; axis < dimension; ++axis) {
    params.extent[axis] = extents.size() == 1 ? extents[0] : extents[axis];
  }
}

void read_stop(py::handle time, py::handle count, SamplerParams& params) {
  if (!time.is_none() && !count.is_none()) {
    raise_value_error("time: cannot be combined with count (one stop rule per call)");
  }
  if (!time.is_none()) {
    params.stop = StopRule::time;
    params.time = read_real(time, "time");
  } else if (!count.is_none()) {
    params.stop = StopRule::count;
    params.count = read_unsigned(count, "count", true);
  }
}

std::uint64_t read_max_memory(py::handle value) {
  const std::uint64_t bytes = read_unsigned(value, "max_memory", true);
  if (bytes == 0) raise_value_error("max_memory: must be at least 1 byte");
  return bytes;
}

int read_threads(py::handle value) {
  if (value.is_none()) return hardware_threads();
  const std::uint64_t threads = read_unsigned(value, "threads");
  if (threads < 1 || threads > static_cast<std::uint64_t>(kMaxThreads)) {
    raise_value_error("threads: must be 1 to " + std::to_string(kMaxThreads));
  }
  return static_cast<int>(threads);
}

void raise_error(const Error& error) {
  const std::string& field = error.field();
  std::string message = error.what();
  if (!field.empty() && message.rfind(field + ": ", 0) == 0) {
    message.erase(0, field.size() + 2);
  }
  const std::string argument = argument_for_field(field);
  if (!argument.empty()) message = argument + ": " + message;
  switch (error.code()) {
    case ErrorCode::invalid_argument:
    case ErrorCode::unsatisfiable:
      throw py::value_error(message);
    case ErrorCode::resource_limit:
      PyErr_SetString(PyExc_MemoryError, message.c_str());
      throw py::error_already_set();
    default:
      throw std::runtime_error(message);
  }
}

}  // namespace pdsgen::python
