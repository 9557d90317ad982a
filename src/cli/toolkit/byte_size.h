// Sizes as users write them for --max-memory ("8G", "512M", "1.5GiB", "100000000"): one grammar
// for pdsgen and pdsanalyze.
#pragma once

#include <cstdint>
#include <string>

namespace pdsgen::cli {

// Bytes, with K, M, G or T meaning powers of 1024 (an optional "i" and "B" after the letter, any
// case), parsed with from_chars (no locale). On success returns true and sets `bytes` (at least 1,
// below 2^64); otherwise returns false and sets `why`: "is not a size such as 512M, 8G or
// 1000000000" or "is out of range (1 byte to 16 EiB)".
bool parse_byte_size(const std::string& text, std::uint64_t& bytes, std::string& why);

}  // namespace pdsgen::cli
