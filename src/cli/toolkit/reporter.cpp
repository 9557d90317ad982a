// One-line messages and the library-field-to-option mapping (reporter.h).
#include "reporter.h"

#include "exit_code.h"

namespace pdsgen::cli {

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

std::string Reporter::usage(const std::string& what) const {
  std::string text = one_line(what);
  if (!text.empty() && text.back() != '.') text += '.';
  return program + ": " + text + " See '" + program + " --help'.";
}

std::string Reporter::failure(const std::string& what) const {
  return failure_prefix + one_line(what);
}

std::string option_for_field(const std::string& field, const FieldOptions& table) {
  const std::string name = field.substr(0, field.find('['));
  for (const FieldOption& entry : table) {
    if (name == entry.field) return entry.option;
  }
  return "";
}

std::string describe(const Error& error, const FieldOptions& table) {
  std::string message = error.what();
  const std::string& field = error.field();
  if (!field.empty() && message.rfind(field + ": ", 0) == 0) {
    message.erase(0, field.size() + 2);
  }
  const std::size_t bracket = field.find('[');
  if (bracket != std::string::npos && bracket + 1 < field.size()) {
    const char axis = "xyz"[(field[bracket + 1] - '0') % 3];
    message = std::string(1, axis) + " extent: " + message;
  }
  const std::string option = option_for_field(field, table);
  return option.empty() ? message : option + ": " + message;
}

}  // namespace pdsgen::cli
