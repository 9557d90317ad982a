// GIL release, Ctrl-C and progress for long calls (long_call.h).
#include "long_call.h"

namespace pdsgen::python {
namespace {

// How often the GIL is taken back to check for signals: well below the "fraction of a second"
// a Ctrl-C may take, and rare enough that the check costs nothing measurable.
constexpr auto kSignalInterval = std::chrono::milliseconds(5);
constexpr auto kReportInterval = std::chrono::milliseconds(100);

}  // namespace

LongCall::LongCall(py::handle progress) {
  if (!progress.is_none() && !PyCallable_Check(progress.ptr())) {
    raise_type_error("progress: expected a callable or None, got " +
                     std::string(py::str(py::type::handle_of(progress).attr("__name__"))));
  }
  progress_ = py::reinterpret_borrow<py::object>(progress);
  last_check_ = last_report_ = std::chrono::steady_clock::now();
}

ProgressCallback LongCall::callback() {
  return [this](double fraction) { return tick(fraction); };
}

bool LongCall::tick(double fraction) {
  const auto now = std::chrono::steady_clock::now();
  const bool report = !progress_.is_none() && now - last_report_ >= kReportInterval;
  if (now - last_check_ < kSignalInterval && !report) return true;
  last_check_ = now;
  const py::gil_scoped_acquire acquire;
  if (PyErr_CheckSignals() != 0) {
    pending_ = std::make_unique<py::error_already_set>();
    return false;
  }
  if (report) {
    last_report_ = now;
    last_fraction_ = fraction;
    try {
      progress_(fraction);
    } catch (py::error_already_set& error) {
      pending_ = std::make_unique<py::error_already_set>(std::move(error));
      return false;
    }
  }
  return true;
}

void LongCall::finish() {
  if (!progress_.is_none() && last_fraction_ != 1.0) progress_(1.0);
  last_fraction_ = 1.0;
}

}  // namespace pdsgen::python
