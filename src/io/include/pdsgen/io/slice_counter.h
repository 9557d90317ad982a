// The slice counter of a 3D image name ("vol_%03d.png"), shared by pdsgen's writers and
// pdsanalyze's reader. Parsed by hand: a user's path is never used as a printf format.
#pragma once

#include <optional>
#include <string>

namespace pdsgen::io {

// A counter "%d", "%Nd" or "%0Nd" (N at most 32) in the file name: path[begin, end).
struct SliceCounter {
  std::size_t begin = 0;  // position of '%'
  std::size_t end = 0;    // one past 'd'
  int width = 0;
  bool zero_pad = false;
};

// The counter in the file-name part of `path` (after the last '/'; a '%' in a directory is an
// ordinary character), or nullopt when there is none. In the file name "%%" stands for a literal
// '%', and so does a '%' that starts no counter when there is no counter. Two counters, or a
// counter and a stray '%', return nullopt and set `error` to the reason.
std::optional<SliceCounter> find_slice_counter(const std::string& path, std::string& error);

// `path` with its counter replaced by z, padded to the counter's width, and "%%" made '%'.
std::string slice_name(const std::string& path, const SliceCounter& counter, int z);

// The file a name without a counter stands for: "%%" in the file name made '%'.
std::string literal_name(const std::string& path);

}  // namespace pdsgen::io
