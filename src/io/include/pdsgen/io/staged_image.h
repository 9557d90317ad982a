// Writing one image through OpenImageIO into a staged temporary, with every byte checked.
// Shared by pdsgen's image outputs and pdsanalyze's pictures (which is why it sits in src/io/,
// on pdsgen_io's include path, rather than in a public header: it names OpenImageIO types).
#pragma once

#include <OpenImageIO/imageio.h>

#include <string>

namespace pdsgen::io {

// Writes `pixels` (spec.width x spec.height x spec.nchannels values of `pixel_type`, rows top
// first) with `out` into `temporary`, a file StagedFiles::stage() created; `destination` names
// it in messages.
//
// Why not just out.open(temporary, spec): OpenImageIO 2.4's PNG writer reports success from
// write_image() and close() after a failed write (full disk, file-size limit), which would
// rename a truncated picture into place. Here the writer gets a proxy on a descriptor from
// open_temporary(): every short write is recorded with its errno, the descriptor's close() is
// checked too, and the file is never opened by name again (an interrupt that removed it cannot
// be undone by a late open). Success means: OpenImageIO's calls returned true and every byte
// reached the descriptor. Throws pdsgen::Error(io, "output") "cannot write 'DESTINATION':
// REASON", REASON from strerror when a write failed ("File too large"), else OpenImageIO's.
void write_staged_image(OIIO::ImageOutput& out, const std::string& temporary,
                        const std::string& destination, const OIIO::ImageSpec& spec,
                        OIIO::TypeDesc pixel_type, const void* pixels);

}  // namespace pdsgen::io
