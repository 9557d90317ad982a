// Option values of both command lines (arguments.h).
#include "arguments.h"

#include <charconv>
#include <cmath>

#include "byte_size.h"
#include "pdsgen/io/provenance.h"

namespace pdsgen::cli {

std::optional<double> parse_number(std::string_view text) {
  double value = 0;
  const char* const end = text.data() + text.size();
  const auto [next, error] = std::from_chars(text.data(), end, value);
  if (error != std::errc() || next != end || text.empty()) return std::nullopt;
  return value;
}

CLI::Validator positive_up_to(double most) {
  return CLI::Validator(
      [most](std::string& text) -> std::string {
        const std::optional<double> v = parse_number(text);
        if (!v || !(*v > 0 && *v <= most))
          return "'" + text + "' is not a number above 0" +
                 (std::isinf(most) ? std::string()
                                   : " and at most " + CLI::detail::to_string(most));
        return "";
      },
      "");
}

std::vector<double> parse_tile_option(const std::string& text) {
  try {
    return io::parse_tile(text);
  } catch (const Error& e) {
    throw UsageError{std::string("--tile: ") + e.what()};
  }
}

std::uint64_t parse_byte_size_option(const std::string& option, const std::string& text) {
  std::uint64_t bytes = 0;
  std::string why;
  if (!parse_byte_size(text, bytes, why)) throw UsageError{option + ": '" + text + "' " + why};
  return bytes;
}

}  // namespace pdsgen::cli
