// The test hold point (pdsgen/io/test_hold.h).
#include "pdsgen/io/test_hold.h"

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

namespace pdsgen::io {
namespace {

struct Hold {
  std::string point;  // empty: no hold requested
  long at = 1;
  std::atomic<long> reached{0};
};

Hold& hold() {
  static Hold* const configured = [] {
    auto* h = new Hold;  // never destroyed: a held thread may outlive static destruction
    if (const char* spec = std::getenv("PDSGEN_TEST_HOLD")) {
      h->point = spec;
      const std::size_t at = h->point.find('@');
      if (at != std::string::npos) {
        h->at = std::max(1L, std::strtol(h->point.c_str() + at + 1, nullptr, 10));
        h->point.resize(at);
      }
    }
    return h;
  }();
  return *configured;
}

}  // namespace

void test_hold(const char* point) {
  Hold& h = hold();
  if (h.point.empty() || h.point != point || ++h.reached != h.at) return;
  const char* file = std::getenv("PDSGEN_TEST_HOLD_FILE");
  const bool marked = file && std::ofstream{file}.good();
  for (std::error_code error;;) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    if (marked && !std::filesystem::exists(file, error) && !error) return;  // released
  }
}

}  // namespace pdsgen::io
