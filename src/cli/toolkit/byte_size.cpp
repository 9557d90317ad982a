// --max-memory sizes (byte_size.h).
#include "byte_size.h"

#include <cctype>
#include <charconv>
#include <cmath>

namespace pdsgen::cli {

bool parse_byte_size(const std::string& text, std::uint64_t& bytes, std::string& why) {
  const char* const end = text.data() + text.size();
  double value = 0;
  const auto [next, error] = std::from_chars(text.data(), end, value);
  std::string unit(next, end);
  for (char& c : unit) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  double scale = 0;
  if (unit.empty() || unit == "B") scale = 1;
  const std::string letters = "KMGT";
  for (std::size_t i = 0; i < letters.size(); ++i) {
    const std::string letter(1, letters[i]);
    if (unit == letter || unit == letter + "B" || unit == letter + "IB") {
      scale = std::ldexp(1.0, 10 * static_cast<int>(i + 1));
    }
  }
  const double total = value * scale;
  if (error != std::errc() || next == text.data() || scale == 0 || !std::isfinite(value)) {
    why = "is not a size such as 512M, 8G or 1000000000";
    return false;
  }
  if (!(total >= 1 && total < 18446744073709551616.0)) {
    why = "is out of range (1 byte to 16 EiB)";
    return false;
  }
  bytes = static_cast<std::uint64_t>(total);
  return true;
}

}  // namespace pdsgen::cli
