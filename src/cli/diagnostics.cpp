// Library error -> option name, exit code and message.
#include "diagnostics.h"

namespace pdsgen::cli {

std::string option_for_field(const std::string& field) {
  if (field.rfind("extent", 0) == 0 || field == "tile") return "--tile";
  if (field == "dimension") return "--dim";
  if (field == "radius") return "--radius";
  if (field == "time") return "--time";
  if (field == "count") return "--count";
  if (field == "seed") return "--seed";
  if (field == "boundary") return "--boundary";
  if (field == "max_memory_bytes") return "--max-memory";
  if (field == "output") return "-o";
  if (field == "type") return "--type";
  if (field == "format") return "--format";
  if (field == "layout") return "--layout";
  if (field == "mask") return "--mask";
  if (field == "input") return "--input";
  return "";
}

ExitCode exit_code_for(ErrorCode code) {
  switch (code) {
    case ErrorCode::invalid_argument:
    case ErrorCode::unsatisfiable:
    case ErrorCode::resource_limit:
      return ExitCode::usage;
    case ErrorCode::io:
    case ErrorCode::cancelled:
      return ExitCode::failure;
  }
  return ExitCode::failure;
}

std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  for (char& c : text) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  return text;
}

std::string usage_message(const std::string& what) {
  std::string text = one_line(what);
  if (!text.empty() && text.back() != '.') text += '.';
  return "pdsgen: " + text + " See 'pdsgen --help'.";
}

std::string describe(const Error& error) {
  std::string message = error.what();
  const std::string& field = error.field();
  // The core prefixes its messages with the field ("extent[1]: ..."): say it in CLI terms.
  if (!field.empty() && message.rfind(field + ": ", 0) == 0) {
    message.erase(0, field.size() + 2);
  }
  if (field.rfind("extent[", 0) == 0 && field.size() > 7) {
    const char axis = "xyz"[(field[7] - '0') % 3];
    message = std::string(1, axis) + " extent: " + message;
  }
  if (field == "max_memory_bytes" && message.rfind("sampling", 0) == 0) {
    message += " (use a smaller --tile, a larger --radius or a larger --max-memory)";
  }
  const std::string option = option_for_field(field);
  return option.empty() ? message : option + ": " + message;
}

}  // namespace pdsgen::cli
