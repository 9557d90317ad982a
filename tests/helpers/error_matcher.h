// A Catch2 matcher for pdsgen::Error, for CHECK_THROWS_MATCHES(expr, pdsgen::Error, ErrorIs(...)):
// the code, the field (one of `fields`, or any when empty) and the start of the message, which
// is never empty.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <catch2/catch.hpp>

#include "pdsgen/error.h"

namespace pdsgen_test {

class ErrorIs : public Catch::MatcherBase<pdsgen::Error> {
 public:
  explicit ErrorIs(pdsgen::ErrorCode code, std::vector<std::string> fields = {},
                   std::string message_start = "")
      : code_(code), fields_(std::move(fields)), start_(std::move(message_start)) {}

  bool match(const pdsgen::Error& e) const override {
    bool field_ok = fields_.empty();
    for (const std::string& field : fields_) field_ok = field_ok || e.field() == field;
    const std::string message = e.what();
    return e.code() == code_ && field_ok && !message.empty() && message.rfind(start_, 0) == 0;
  }

  std::string describe() const override {
    std::string text = "is a pdsgen::Error with code " + std::to_string(static_cast<int>(code_));
    if (!fields_.empty()) {
      text += " and field";
      for (const std::string& field : fields_) text += " '" + field + "'";
    }
    if (!start_.empty()) text += " and a message starting '" + start_ + "'";
    return text;
  }

 private:
  pdsgen::ErrorCode code_;
  std::vector<std::string> fields_;
  std::string start_;
};

// The field of the pdsgen::Error that f() throws; "(nothing thrown)" when it throws none.
template <typename F>
std::string thrown_field(F&& f) {
  try {
    f();
  } catch (const pdsgen::Error& e) {
    return e.field();
  }
  return "(nothing thrown)";
}

}  // namespace pdsgen_test
