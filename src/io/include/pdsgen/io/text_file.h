// A whole text file written through a staged temporary (pdsanalyze's SVG pictures): every
// failure of open, write, flush or close is a pdsgen::Error(io) naming `destination`.
#pragma once

#include <string>
#include <string_view>

#include "pdsgen/io/staged_files.h"

namespace pdsgen::io {

void write_staged_text(StagedFiles& staging, const std::string& destination, std::string_view text);

}  // namespace pdsgen::io
