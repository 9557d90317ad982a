// Counting operator new/delete (counting_new.h), for the memory tests and the benchmark. Every
// form is replaced, aligned ones included, so that no block is allocated by one family and freed
// by another (Catch2 allocates with the nothrow form and frees with the plain one). Each block
// carries its size in a header in front of it, so operator delete subtracts exactly what was
// added (malloc_usable_size would count allocator slack instead of what the program asked for).
#include "counting_new.h"

#include <atomic>
#include <cstdlib>
#include <new>

namespace {

// Atomic: the sampler allocates on several threads.
std::atomic<std::size_t> g_live{0};
std::atomic<std::size_t> g_peak{0};

// Header size: keeps the returned block aligned to alignof(std::max_align_t).
constexpr std::size_t kHeader = alignof(std::max_align_t);

void note_alloc(std::size_t size) {
  const std::size_t live = g_live.fetch_add(size) + size;
  std::size_t peak = g_peak.load();
  while (live > peak && !g_peak.compare_exchange_weak(peak, live)) {
  }
}

void* counted_alloc(std::size_t size) noexcept {
  void* base = std::malloc(size + kHeader);
  if (!base) return nullptr;
  *static_cast<std::size_t*>(base) = size;
  note_alloc(size);
  return static_cast<char*>(base) + kHeader;
}

void counted_free(void* p) noexcept {
  if (!p) return;
  char* base = static_cast<char*>(p) - kHeader;
  g_live -= *reinterpret_cast<std::size_t*>(base);
  std::free(base);
}

// Over-aligned blocks: the header is one alignment unit, the size sits at its end.
void* counted_alloc_aligned(std::size_t size, std::align_val_t align) noexcept {
  const auto a = static_cast<std::size_t>(align);
  const std::size_t total = (size + a + a - 1) / a * a;  // aligned_alloc wants a multiple
  void* base = std::aligned_alloc(a, total);
  if (!base) return nullptr;
  char* user = static_cast<char*>(base) + a;
  *reinterpret_cast<std::size_t*>(user - sizeof(std::size_t)) = size;
  note_alloc(size);
  return user;
}

void counted_free_aligned(void* p, std::align_val_t align) noexcept {
  if (!p) return;
  char* user = static_cast<char*>(p);
  g_live -= *reinterpret_cast<std::size_t*>(user - sizeof(std::size_t));
  std::free(user - static_cast<std::size_t>(align));
}

void* checked(void* p) {
  if (!p) throw std::bad_alloc();
  return p;
}

}  // namespace

void* operator new(std::size_t size) {
  return checked(counted_alloc(size));
}
void* operator new[](std::size_t size) {
  return checked(counted_alloc(size));
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  return counted_alloc(size);
}
void* operator new[](std::size_t size, const std::nothrow_t&) noexcept {
  return counted_alloc(size);
}
void operator delete(void* p) noexcept {
  counted_free(p);
}
void operator delete[](void* p) noexcept {
  counted_free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  counted_free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  counted_free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
  counted_free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
  counted_free(p);
}

void* operator new(std::size_t size, std::align_val_t align) {
  return checked(counted_alloc_aligned(size, align));
}
void* operator new[](std::size_t size, std::align_val_t align) {
  return checked(counted_alloc_aligned(size, align));
}
void* operator new(std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  return counted_alloc_aligned(size, align);
}
void* operator new[](std::size_t size, std::align_val_t align, const std::nothrow_t&) noexcept {
  return counted_alloc_aligned(size, align);
}
void operator delete(void* p, std::align_val_t align) noexcept {
  counted_free_aligned(p, align);
}
void operator delete[](void* p, std::align_val_t align) noexcept {
  counted_free_aligned(p, align);
}
void operator delete(void* p, std::size_t, std::align_val_t align) noexcept {
  counted_free_aligned(p, align);
}
void operator delete[](void* p, std::size_t, std::align_val_t align) noexcept {
  counted_free_aligned(p, align);
}
void operator delete(void* p, std::align_val_t align, const std::nothrow_t&) noexcept {
  counted_free_aligned(p, align);
}
void operator delete[](void* p, std::align_val_t align, const std::nothrow_t&) noexcept {
  counted_free_aligned(p, align);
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
