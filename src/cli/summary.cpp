// Summary formats; fmt keeps them locale-independent.
#include "summary.h"

#include <fmt/format.h>

#include "pdsgen/io/json.h"

namespace pdsgen::cli {

std::string summary_line(const RunSummary& s) {
  return fmt::format("{} points, coverage {:.6f}, {:.3f} CPU seconds", s.points, s.coverage,
                     s.cpu_seconds);
}

std::string summary_json(const RunSummary& s, const std::string& software) {
  std::string files;
  for (const std::string& file : s.files) {
    files += (files.empty() ? "" : ", ") + io::json_string(file);
  }
  return fmt::format(
      "{{\"software\": {}, \"parameters\": {}, \"points\": {}, \"coverage\": {}, "
      "\"cpu_seconds\": {}, \"files\": [{}]}}",
      io::json_string(software), io::json_parameters(s.params, {}, s.map_path, s.map_hash),
      s.points, s.coverage, s.cpu_seconds, files);
}

}  // namespace pdsgen::cli
