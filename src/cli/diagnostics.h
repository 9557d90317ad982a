// How pdsgen reports problems: the toolkit's reporter (toolkit/reporter.h) with pdsgen's words
// and its one table of library fields and options.
#pragma once

#include <string>

#include "exit_code.h"
#include "pdsgen/error.h"
#include "reporter.h"

namespace pdsgen::cli {

// pdsgen's wording: "pdsgen: ... See 'pdsgen --help'." and "pdsgen: error: ...".
extern const Reporter kPdsgenReporter;

// The command-line option behind a library field name (one table, diagnostics.cpp):
// "extent[1]" and "size[1]" -> "--tile", "radius" -> "--radius", "output" -> "-o"; empty when
// there is none.
std::string option_for_field(const std::string& field);

// "pdsgen: --radius: must be a finite number > 0. See 'pdsgen --help'." (one line).
std::string usage_message(const std::string& what);

// The message for a library error, naming the option: "--tile: y extent: must be ...".
std::string describe(const Error& error);

}  // namespace pdsgen::cli
