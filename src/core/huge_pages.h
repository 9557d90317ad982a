// Internal to the core: large arrays that ask to be backed by transparent huge pages.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace pdsgen::detail {

// A large box's grid spans hundreds of megabytes that visits read at scattered cells: with
// 4 KiB pages most of those reads miss the TLB, and every page faults when first touched. Where
// the kernel grants huge pages on request (Linux, transparent_hugepage "madvise" or "always"),
// the array's 2 MiB-aligned interior asks for them: at 2D 10^6 and 10^7 points, with the point
// blocks' groups (ChunkedStore), 7-15 % of the CPU time and 85-97 % of the page faults went
// (README.md, Performance). Advice only: the values are the same, and where it is unsupported
// or refused nothing changes.
inline constexpr std::size_t kHugePageBytes = std::size_t{1} << 21;

inline void advise_huge_pages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHugePage = kHugePageBytes;
  const auto first = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (first + kHugePage - 1) & ~(kHugePage - 1);
  const std::uintptr_t end = (first + bytes) & ~(kHugePage - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

// n uninitialised elements, as new T[n], whose pages may be huge ones.
template <typename T>
std::unique_ptr<T[]> new_large_array(std::size_t n) {
  std::unique_ptr<T[]> array(new T[n]);
  advise_huge_pages(array.get(), n * sizeof(T));
  return array;
}

}  // namespace pdsgen::detail
