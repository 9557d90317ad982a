// Internal to the core: storage that grows in fixed chunks that never move, so that one thread
// can read an element while another thread adds elements. The sampler keeps its points and the
// covers of its cells in these: a visit on one thread reads the points of cells that another
// thread fills.
#pragma once

#include <cassert>
#include <cstdint>
#include <mutex>
#include <vector>

namespace pdsgen::detail {

// Elements are addressed by a 32-bit id: chunk * chunk_size + offset. The chunk table is sized
// once, for the most elements the caller can ever need, so it never moves either.
template <typename T>
class ChunkedStore {
 public:
  // chunk_bits: log2 of the elements per chunk; max_chunks: the table's size.
  ChunkedStore(int chunk_bits, std::uint64_t max_chunks)
      : chunk_bits_(chunk_bits), table_(static_cast<std::size_t>(max_chunks)) {
    assert(chunk_bits >= 0 && chunk_bits < 32);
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
    table_[used_] = new T[chunk_size()];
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
      delete[] table_[k];
      table_[k] = nullptr;
    }
    used_ = 0;
  }

 private:
  const int chunk_bits_;
  std::mutex mutex_;
  std::vector<T*> table_;  // owned
  std::size_t used_ = 0;
};

}  // namespace pdsgen::detail
