// NumPy arrays that take over a std::vector's buffer: no copy, the vector is freed when the
// array (and every view of it) is gone.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <vector>

namespace pdsgen::python {

namespace py = pybind11;

// A C-contiguous array of `shape` over `values` (whose size must be the shape's product), of
// dtype `dtype` (default: T's); the vector moves into a capsule the array owns.
template <typename T>
py::array hand_over(std::vector<T>&& values, const std::vector<py::ssize_t>& shape,
                    py::dtype dtype = py::dtype::of<T>()) {
  if (values.empty()) values.reserve(1);  // a real pointer even for zero elements
  auto* owner = new std::vector<T>(std::move(values));
  const py::capsule capsule(owner, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t stride = sizeof(T);
  for (std::size_t i = shape.size(); i-- > 0;) {
    strides[i] = stride;
    stride *= shape[i];
  }
  return py::array(dtype, shape, strides, owner->data(), capsule);
}

}  // namespace pdsgen::python
