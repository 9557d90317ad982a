// A whole text file through a staged temporary (text_file.h).
#include "pdsgen/io/text_file.h"

#include "file_writer.h"

namespace pdsgen::io {

void write_staged_text(StagedFiles& staging, const std::string& destination,
                       std::string_view text) {
  detail::FileWriter out(staging.stage(destination), destination);
  out.write(text);
  out.close();
}

}  // namespace pdsgen::io
