// Heap accounting for tests: linking counting_new.cpp replaces the global operator new and
// delete with versions that count the bytes live and the highest count since the last
// reset_heap_peak(). Single-threaded use only (the sampler and the CLI run on one thread).
#pragma once

#include <cstddef>

namespace pdsgen::test {

std::size_t heap_live();
std::size_t heap_peak();
// Starts a new peak at the current live count.
void reset_heap_peak();

}  // namespace pdsgen::test
