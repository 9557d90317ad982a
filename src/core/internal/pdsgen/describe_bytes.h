// Internal, not installed: a byte count in words, for the messages of the library, the command
// lines and the Python module (defined in src/core/sampler_params.cpp).
#pragma once

#include <string>

namespace pdsgen {

// "512 bytes", "3.5 MiB", "21 EiB", "more than 1e300 bytes".
std::string describe_bytes(double bytes);

}  // namespace pdsgen
