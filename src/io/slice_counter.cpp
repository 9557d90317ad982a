// Slice counters (slice_counter.h).
#include "pdsgen/io/slice_counter.h"

namespace pdsgen::io {
namespace {

// Where the file-name part of `path` starts.
std::size_t name_start(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? 0 : slash + 1;
}

// `text` with every "%%" made one '%'.
std::string unescaped(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    out += text[i];
    if (text[i] == '%' && i + 1 < text.size() && text[i + 1] == '%') ++i;
  }
  return out;
}

// A counter starting at path[at] ('%'), or nullopt when none starts there.
std::optional<SliceCounter> counter_at(const std::string& path, std::size_t at) {
  SliceCounter counter;
  counter.begin = at;
  std::size_t i = at + 1;
  if (i < path.size() && path[i] == '0') {
    counter.zero_pad = true;
    ++i;
  }
  for (; i < path.size() && path[i] >= '0' && path[i] <= '9' && counter.width <= 32; ++i) {
    counter.width = counter.width * 10 + (path[i] - '0');
  }
  if (i >= path.size() || path[i] != 'd' || counter.width > 32) return std::nullopt;
  counter.end = i + 1;
  return counter;
}

}  // namespace

std::optional<SliceCounter> find_slice_counter(const std::string& path, std::string& error) {
  error.clear();
  std::optional<SliceCounter> found;
  bool stray = false;
  for (std::size_t i = name_start(path); i < path.size(); ++i) {
    if (path[i] != '%') continue;
    if (i + 1 < path.size() && path[i + 1] == '%') {
      ++i;  // "%%": a literal '%'
      continue;
    }
    const std::optional<SliceCounter> counter = counter_at(path, i);
    if (!counter) {
      stray = true;
      continue;
    }
    if (found) {
      error = "holds more than one slice counter; use one such as %03d (%% for a literal %)";
      return std::nullopt;
    }
    found = counter;
    i = counter->end - 1;
  }
  if (found && stray) {
    error = "'%' must start a slice counter such as %d or %03d; write %% for a literal %";
    return std::nullopt;
  }
  return found;
}

std::string slice_name(const std::string& path, const SliceCounter& counter, int z) {
  std::string number = std::to_string(z);
  if (number.size() < static_cast<std::size_t>(counter.width)) {
    number.insert(0, static_cast<std::size_t>(counter.width) - number.size(),
                  counter.zero_pad ? '0' : ' ');
  }
  const std::size_t name = name_start(path);
  return path.substr(0, name) + unescaped(path.substr(name, counter.begin - name)) + number +
         unescaped(path.substr(counter.end));
}

std::string literal_name(const std::string& path) {
  const std::size_t name = name_start(path);
  return path.substr(0, name) + unescaped(path.substr(name));
}

}  // namespace pdsgen::io
