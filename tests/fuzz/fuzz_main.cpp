// libFuzzer entry point for one target of targets.h, chosen at compile time by
// PDSGEN_FUZZ_TARGET (fuzz_point_ply is built with -DPDSGEN_FUZZ_TARGET=point_ply). An exception
// other than pdsgen::Error is a finding: it aborts, so libFuzzer saves the input.
#include <cstdio>
#include <cstdlib>
#include <exception>

#include "targets.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    pdsgen::fuzz::PDSGEN_FUZZ_TARGET(data, size);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unexpected exception: %s\n", e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "unexpected exception of an unknown type\n");
    std::abort();
  }
  return 0;
}
