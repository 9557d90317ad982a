// Library error -> option name and message, in pdsgen's words.
#include "diagnostics.h"

namespace pdsgen::cli {
namespace {

// Library field -> pdsgen option: the one table of the mapping.
const FieldOptions kFieldOptions{
    {"extent", "--tile"},  // SamplerParams::extent, PointSet::extent
    {"size", "--tile"},    // ThresholdParams::size
    {"tile", "--tile"},    // the io library's tile grammar and image checks
    {"dimension", "--dim"},
    {"radius", "--radius"},
    {"time", "--time"},
    {"count", "--count"},
    {"seed", "--seed"},
    {"boundary", "--boundary"},
    {"max_memory_bytes", "--max-memory"},
    {"output", "-o"},
    {"type", "--type"},
    {"format", "--format"},
    {"layout", "--layout"},
    {"mask", "--mask"},
    {"input", "--input"},
    {"density", "--density"},        // the CLI's name for a density SpacingMap (spacing_map.h)
    {"radius_map", "--radius-map"},  // and for a radius map
    {"radius_max", "--radius-max"},
    {"conflict", "--conflict"},
};

}  // namespace

const Reporter kPdsgenReporter{"pdsgen", "pdsgen: error: "};

std::string option_for_field(const std::string& field) {
  return cli::option_for_field(field, kFieldOptions);
}

std::string usage_message(const std::string& what) {
  return kPdsgenReporter.usage(what);
}

std::string describe(const Error& error) {
  std::string message = cli::describe(error, kFieldOptions);
  if (error.field() == "max_memory_bytes" && message.rfind("--max-memory: sampling", 0) == 0) {
    message += " (use a smaller --tile, a larger --radius or a larger --max-memory)";
  }
  return message;
}

}  // namespace pdsgen::cli
