// What pdsgen prints on stdout after a run: one summary line, or a JSON object with --json.
#pragma once

#include <string>
#include <vector>

#include "pdsgen/sampler.h"

namespace pdsgen::cli {

struct RunSummary {
  SamplerParams params;
  std::size_t points = 0;
  double coverage = 0;
  double cpu_seconds = 0;  // sampling only, not writing
  std::vector<std::string> files;
  std::string map_path, map_hash;  // with a map (params.spacing)
};

// "11411 points, coverage 0.547123, 0.052 CPU seconds"
std::string summary_line(const RunSummary& summary);

// {"software": "pdsgen 0.1.0", "parameters": {...}, "points": ..., "coverage": ...,
//  "cpu_seconds": ..., "files": [...]} on one line.
std::string summary_json(const RunSummary& summary, const std::string& software);

}  // namespace pdsgen::cli
