// The thread-count settings shared by every job (sampler.h), beside parallel.h's loop.
#include <string>
#include <thread>

#include "parallel.h"
#include "pdsgen/error.h"
#include "pdsgen/sampler.h"

namespace pdsgen {

int hardware_threads() {
  const unsigned count = std::thread::hardware_concurrency();
  return count == 0 ? 1 : static_cast<int>(std::min<unsigned>(count, kMaxThreads));
}

void validate_threads(int threads) {
  if (threads < 1 || threads > kMaxThreads) {
    throw Error(ErrorCode::invalid_argument, "threads",
                "threads: must be 1 to " + std::to_string(kMaxThreads) + ", got " +
                    std::to_string(threads));
  }
}

}  // namespace pdsgen
