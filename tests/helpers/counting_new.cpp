// Counting operator new/delete (counting_new.h). Each block carries its size in a header of
// max_align_t's alignment, so the pointers handed out keep the alignment new guarantees.
#include "counting_new.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
// Atomic: the sampler allocates on several threads.
std::atomic<std::size_t> g_live{0};
std::atomic<std::size_t> g_peak{0};
constexpr std::size_t kHeader = alignof(std::max_align_t);

// Every non-aligned form is replaced, so that no block is allocated by one family and freed by
// another (a sanitizer runtime or libstdc++ provides the forms left out: Catch2 allocates with
// the nothrow form and frees with the plain one). Aligned forms keep the runtime's pair, uncounted.
void* counted_new(std::size_t size) noexcept {
  auto* block = static_cast<unsigned char*>(std::malloc(size + kHeader));
  if (!block) return nullptr;
  *reinterpret_cast<std::size_t*>(block) = size;
  const std::size_t live = g_live.fetch_add(size) + size;
  std::size_t peak = g_peak.load();
  while (live > peak && !g_peak.compare_exchange_weak(peak, live)) {
  }
  return block + kHeader;
}

void counted_delete(void* p) noexcept {
  if (!p) return;
  unsigned char* block = static_cast<unsigned char*>(p) - kHeader;
  g_live -= *reinterpret_cast<std::size_t*>(block);
  std::free(block);
}

}  // namespace

void* operator new(std::size_t size) {
  if (void* p = counted_new(size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  if (void* p = counted_new(size)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return counted_new(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return counted_new(size);
}
void operator delete(void* p) noexcept {
  counted_delete(p);
}
void operator delete[](void* p) noexcept {
  counted_delete(p);
}
void operator delete(void* p, std::size_t) noexcept {
  counted_delete(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  counted_delete(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  counted_delete(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  counted_delete(p);
}

namespace pdsgen::test {

std::size_t heap_live() {
  return g_live;
}
std::size_t heap_peak() {
  return g_peak;
}
void reset_heap_peak() {
  g_peak.store(g_live.load());
}

}  // namespace pdsgen::test
