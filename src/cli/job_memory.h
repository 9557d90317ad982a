// The memory budget of a whole pdsgen job (--max-memory): the sampler's own estimate covers one
// point set; a job also keeps every channel's result, may read an input file, build threshold
// masks and hold image buffers while writing. Checked before any of it is allocated.
#pragma once

#include <cstdint>
#include <string>

#include "options.h"

namespace pdsgen::cli {

struct JobMemory {
  double bytes = 0;   // the estimated peak heap of the job
  std::string phase;  // when it is reached: "sampling", "reading 'in.csv'", "writing 'm.exr'"
};

// The job's peak estimate. Reads only the size of --input (a file that cannot be stat()ed
// counts as empty: reading it reports the real error).
JobMemory job_memory(const Options& options);

// The most bytes of --input the budget allows (at most io::kMaxPointFileBytes): the bound on
// reading a stream, whose size is not known before (standard input), or a file that grows.
std::uint64_t input_byte_limit(const Options& options);

// Throws pdsgen::Error(resource_limit, "max_memory_bytes") when job_memory() exceeds
// options.sampler.max_memory_bytes; the message gives the estimate, the phase and the limit.
void check_memory_budget(const Options& options);

}  // namespace pdsgen::cli
