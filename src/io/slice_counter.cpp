// Slice counters (slice_counter.h).
#include "slice_counter.h"

namespace pdsgen::io {

std::optional<SliceCounter> find_slice_counter(const std::string& path, std::string& error) {
  error.clear();
  const std::size_t slash = path.find_last_of('/');
  const std::size_t name = slash == std::string::npos ? 0 : slash + 1;
  const std::size_t percent = path.find('%', name);
  if (percent == std::string::npos) return std::nullopt;
  SliceCounter counter;
  counter.begin = percent;
  std::size_t i = percent + 1;
  if (i < path.size() && path[i] == '0') {
    counter.zero_pad = true;
    ++i;
  }
  for (; i < path.size() && path[i] >= '0' && path[i] <= '9' && counter.width <= 32; ++i) {
    counter.width = counter.width * 10 + (path[i] - '0');
  }
  if (i >= path.size() || path[i] != 'd' || counter.width > 32) {
    error = "'%' must start a slice counter such as %d or %03d";
    return std::nullopt;
  }
  counter.end = i + 1;
  if (path.find('%', counter.end) != std::string::npos) {
    error = "holds more than one '%'; use one slice counter such as %03d";
    return std::nullopt;
  }
  return counter;
}

std::string slice_name(const std::string& path, const SliceCounter& counter, int z) {
  std::string number = std::to_string(z);
  if (number.size() < static_cast<std::size_t>(counter.width)) {
    number.insert(0, static_cast<std::size_t>(counter.width) - number.size(),
                  counter.zero_pad ? '0' : ' ');
  }
  return path.substr(0, counter.begin) + number + path.substr(counter.end);
}

}  // namespace pdsgen::io
