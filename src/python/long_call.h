// Running a long library call from Python: the GIL is released while it works, and the
// library's progress callback takes the GIL back every few milliseconds to look for a pending
// signal (Ctrl-C) and, every tenth of a second, to call the user's progress callable. A pending
// KeyboardInterrupt, or an exception raised by the callable, cancels the call and is raised
// from it once the library has unwound.
#pragma once

#include <pybind11/pybind11.h>

#include <chrono>
#include <memory>
#include <utility>

#include "arguments.h"
#include "pdsgen/sampler.h"

namespace pdsgen::python {

class LongCall {
 public:
  // `progress`: None or a callable taking the fraction done (0 to 1).
  explicit LongCall(py::handle progress);

  // The callback to hand to the library. Call it only while the GIL is released (run()).
  ProgressCallback callback();

  // Calls `work` (which calls the library with callback()) without the GIL; library errors and
  // a cancellation become the Python exception they stand for.
  template <typename Work>
  auto run(Work&& work) -> decltype(work()) {
    try {
      const py::gil_scoped_release release;
      return work();
    } catch (const Error& error) {
      if (pending_) throw *pending_;
      raise_error(error);
    } catch (...) {
      if (pending_) throw *pending_;
      throw;
    }
  }

  // Also reports the end (fraction 1) when nothing else did lately, with the GIL held.
  void finish();

 private:
  bool tick(double fraction);

  py::object progress_;
  std::unique_ptr<py::error_already_set> pending_;
  std::chrono::steady_clock::time_point last_check_;
  std::chrono::steady_clock::time_point last_report_;
  double last_fraction_ = -1;
};

}  // namespace pdsgen::python
