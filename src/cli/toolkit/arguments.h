// Option values as both command lines read them: numbers (from_chars: no locale), --tile (the
// one grammar, io::parse_tile), byte sizes, and enumerated names from the io library's tables.
// Every failure is a UsageError naming the option.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "pdsgen/io/names.h"
#include "reporter.h"

namespace pdsgen::cli {

// All of `text` as a double (from_chars syntax: no sign '+', no blanks), nullopt otherwise.
std::optional<double> parse_number(std::string_view text);

// A CLI11 check for a number in (0, most]; CLI11's own PositiveNumber and Range print their
// bounds with six decimals (the largest double in 300 digits).
CLI::Validator positive_up_to(double most);

// --tile: 1 to 3 positive extents (io::parse_tile); a UsageError "--tile: ..." otherwise.
std::vector<double> parse_tile_option(const std::string& text);

// A byte count with an optional K, M, G or T suffix (parse_byte_size) for `option`.
std::uint64_t parse_byte_size_option(const std::string& option, const std::string& text);

// The names of an enumerated option's values; the first is the default where there is one.
template <typename Enum>
using Names = std::vector<std::pair<std::string, Enum>>;

template <typename Enum, std::size_t N>
Names<Enum> names_from(const io::Named<Enum> (&table)[N]) {
  Names<Enum> names;
  for (const io::Named<Enum>& entry : table) names.emplace_back(entry.name, entry.value);
  return names;
}

// "periodic|bounded".
template <typename Enum>
std::string names_of(const Names<Enum>& names) {
  std::string out;
  for (const auto& entry : names) out += (out.empty() ? "" : "|") + entry.first;
  return out;
}

// Accepts exactly the listed names (CLI11's own enum transformers print internal numbers in
// help and errors). The message becomes "--boundary: 'foo' is not one of periodic|bounded".
template <typename Enum>
CLI::Validator one_of(const Names<Enum>& names) {
  const std::string list = names_of(names);
  return CLI::Validator(
      [names, list](std::string& value) -> std::string {
        for (const auto& entry : names) {
          if (entry.first == value) return "";
        }
        return "'" + value + "' is not one of " + list;
      },
      "");
}

template <typename Enum>
Enum value_of(const Names<Enum>& names, const std::string& text) {
  for (const auto& entry : names) {
    if (entry.first == text) return entry.second;
  }
  return names.front().second;  // unreachable: one_of() checked the text
}

}  // namespace pdsgen::cli
