// Counting operator new/delete (counting_new.h). Each block carries its size in a header of
// max_align_t's alignment, so the pointers handed out keep the alignment new guarantees.
#include "counting_new.h"

#include <cstdlib>
#include <new>

namespace {
std::size_t g_live = 0;
std::size_t g_peak = 0;
constexpr std::size_t kHeader = alignof(std::max_align_t);
}  // namespace

void* operator new(std::size_t size) {
  auto* block = static_cast<unsigned char*>(std::malloc(size + kHeader));
  if (!block) throw std::bad_alloc();
  *reinterpret_cast<std::size_t*>(block) = size;
  g_live += size;
  if (g_live > g_peak) g_peak = g_live;
  return block + kHeader;
}

void operator delete(void* p) noexcept {
  if (!p) return;
  unsigned char* block = static_cast<unsigned char*>(p) - kHeader;
  g_live -= *reinterpret_cast<std::size_t*>(block);
  std::free(block);
}

void operator delete(void* p, std::size_t) noexcept {
  operator delete(p);
}

namespace pdsgen::test {

std::size_t heap_live() {
  return g_live;
}
std::size_t heap_peak() {
  return g_peak;
}
void reset_heap_peak() {
  g_peak = g_live;
}

}  // namespace pdsgen::test
