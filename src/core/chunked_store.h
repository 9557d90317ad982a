// Internal to the core: storage that grows in fixed chunks that never move, so that one thread
// can read an element while another thread adds elements. The sampler keeps its points and the
// covers of its cells in these: a visit on one thread reads the points of cells that another
// thread fills.
#pragma once

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <new>
#include <vector>

#include "huge_pages.h"

namespace pdsgen::detail {

// Elements are addressed by a 32-bit id: chunk * chunk_size + offset. The chunk table is sized
// once, for the most elements the caller can ever need, so it never moves either.
template <typename T>
class ChunkedStore {
 public:
  // chunk_bits: log2 of the elements per chunk; max_chunks: the table's size; group: chunks
  // allocated together, in one huge page (kHugePageBytes, aligned) when group > 1.
  ChunkedStore(int chunk_bits, std::uint64_t max_chunks, std::size_t group = 1)
      : chunk_bits_(chunk_bits), group_(group), table_(static_cast<std::size_t>(max_chunks)) {
    assert(chunk_bits >= 0 && chunk_bits < 32 && group >= 1);
    assert(group == 1 || group * chunk_size() * sizeof(T) <= kHugePageBytes);
  }
  ~ChunkedStore() { clear(); }
  ChunkedStore(const ChunkedStore&) = delete;
  ChunkedStore& operator=(const ChunkedStore&) = delete;

  std::uint32_t chunk_size() const { return std::uint32_t{1} << chunk_bits_; }

  // A new chunk; returns the id of its first element, or kFull when the table is full.
  static constexpr std::uint32_t kFull = 0xffffffffu;
  std::uint32_t add_chunk() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (used_ == table_.size()) return kFull;
    const std::uint64_t first = static_cast<std::uint64_t>(used_) << chunk_bits_;
    if (first + chunk_size() >= kFull) return kFull;
    table_[used_] = used_ % group_ == 0 ? allocate(used_) : table_[used_ - 1] + chunk_size();
    ++used_;
    return static_cast<std::uint32_t>(first);
  }

  T& operator[](std::uint32_t id) { return table_[id >> chunk_bits_][id & (chunk_size() - 1)]; }
  const T& operator[](std::uint32_t id) const {
    return table_[id >> chunk_bits_][id & (chunk_size() - 1)];
  }

  // The chunks, for loops that hoist the table out of their body.
  T* const* chunks() const { return table_.data(); }

  // Frees every chunk (the elements' destructors run).
  void clear() {
    std::lock_guard<std::mutex> lock(mutex_);
    for (std::size_t k = 0; k < used_; ++k) {
      if (k % group_ == 0) release(k);
    }
    std::fill(table_.begin(), table_.begin() + static_cast<std::ptrdiff_t>(used_), nullptr);
    used_ = 0;
  }

 private:
  // The elements of the group whose first chunk is k (the last group may be cut short by the
  // table's end).
  std::size_t group_elements(std::size_t k) const {
    return std::min(group_, table_.size() - k) * chunk_size();
  }
  T* allocate(std::size_t k) {
    const std::size_t n = group_elements(k);
    if (group_ == 1) return new T[n];
    void* memory = ::operator new (kHugePageBytes, std::align_val_t{kHugePageBytes});
    advise_huge_pages(memory, kHugePageBytes);
    T* first = static_cast<T*>(memory);
    std::uninitialized_default_construct_n(first, n);
    return first;
  }
  void release(std::size_t k) {
    if (group_ == 1) {
      delete[] table_[k];
      return;
    }
    std::destroy_n(table_[k], group_elements(k));
    ::operator delete (table_[k], std::align_val_t{kHugePageBytes});
  }

  const int chunk_bits_;
  const std::size_t group_;
  std::mutex mutex_;
  std::vector<T*> table_;  // owned
  std::size_t used_ = 0;
};

}  // namespace pdsgen::detail
