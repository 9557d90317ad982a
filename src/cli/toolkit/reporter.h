// One-line messages of both command lines, and the library-field-to-option mapping. Only the
// command lines talk to the user; the libraries just throw.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "pdsgen/error.h"

namespace pdsgen::cli {

// A usage problem found after CLI11's own checks; `what` names the option.
struct UsageError {
  std::string what;
};

// One line: trailing blanks and newlines dropped, newlines inside become spaces.
std::string one_line(std::string text);

// How a program words its messages.
struct Reporter {
  std::string program;         // "pdsgen"
  std::string failure_prefix;  // what starts a failure line: "pdsgen: error: "

  // "pdsgen: --radius: must be a finite number > 0. See 'pdsgen --help'." (one line, no '\n').
  std::string usage(const std::string& what) const;
  // failure_prefix + one_line(what).
  std::string failure(const std::string& what) const;
};

// A library field name ("extent", "radius") and the option that sets it ("--tile").
struct FieldOption {
  const char* field;
  const char* option;
};
using FieldOptions = std::vector<FieldOption>;

// The option of `field` in `table`, matching a field with an axis ("extent[1]", "size[1]") by its
// name without the axis; empty when there is none.
std::string option_for_field(const std::string& field, const FieldOptions& table);

// A library error in option terms: the message without its "field: " prefix, an axis field
// ("extent[1]") said as "y extent: ", and the option in front: "--tile: y extent: must be ...".
std::string describe(const Error& error, const FieldOptions& table);

}  // namespace pdsgen::cli
