// Internal to the engine: the cover slots: where covers live between visits (2D as they are, 3D
// packed) and their pool (SAMPLER.md, "Memory"). Member functions of Sampler, included at the end
// of sampler_engine.h, which declares them.
#pragma once

#include "sampler_engine.h"

namespace pdsgen {
namespace {

// Unit u has no free space left: its cover goes back and it proposes no more.
template <int D, bool V>
inline void Sampler<D, V>::finish(Worker& w, std::int64_t u, std::uint32_t slot) {
  release_cover(w, slot);
  state_[u] = kDone;
  set_unit_time(u, kInfinity);
}

// Cuts a tail down to its first `kept` sub-cells. Splits grow tails by doubling and prunes
// shrink them, so a 2D slot's tail far below its capacity gives the rest back. A 3D tail is the
// unpacked cover's, whose buffer serves every visit, and its slot stores only what is left.
template <int D, bool V>
inline void Sampler<D, V>::shrink_tail(Worker& w, std::vector<SubCell>& tail, std::size_t kept) {
  w.live_subcells -= tail.size() - kept;
  tail.resize(kept);
  if (D == 2 && tail.capacity() > 2 * kept + 4) tail.shrink_to_fit();
}

// Makes slot's cover the working one (w.cover).
template <int D, bool V>
inline void Sampler<D, V>::load_cover(Worker& w, std::uint32_t slot) {
  if constexpr (D == 2) {
    w.cover = &covers_[slot];
  } else {
    covers_[slot].unpack(w.unpacked, kLevelMeasure[kMaskLevel], kLevelMeasure.data());
    if constexpr (V) w.unpacked.r_lo = w.r_lo;
    w.cover = &w.unpacked;
  }
}

// The slot's `seen` (3D: rounded down).
template <int D, bool V>
inline double Sampler<D, V>::stored_seen(std::uint32_t slot) const {
  if constexpr (D == 2) {
    return covers_[slot].seen;
  } else {
    return covers_[slot].seen();
  }
}

// Cover slots: each worker keeps a list of free ones; beyond two chunks' worth it hands a
// chunk back to the shared pool, and it takes from the pool before it adds a chunk, so the
// store never holds more than the live covers and a few chunks per worker.
template <int D, bool V>
inline std::uint32_t Sampler<D, V>::acquire_cover(Worker& w) {
  if (w.free_covers.empty()) {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    const std::size_t take = std::min(pooled_covers_.size(), kCoversPerChunk);
    w.free_covers.assign(pooled_covers_.end() - static_cast<std::ptrdiff_t>(take),
                         pooled_covers_.end());
    pooled_covers_.resize(pooled_covers_.size() - take);
  }
  if (w.free_covers.empty()) {
    const std::uint32_t first = covers_.add_chunk();
    if (first == covers_.kFull) {
      throw Error(ErrorCode::resource_limit, "extent", "too many cells hold a cover");
    }
    for (std::size_t k = kCoversPerChunk; k-- > 0;) {
      w.free_covers.push_back(first + static_cast<std::uint32_t>(k));
    }
  }
  const std::uint32_t slot = w.free_covers.back();
  w.free_covers.pop_back();
  return slot;
}

template <int D, bool V>
inline void Sampler<D, V>::release_cover(Worker& w, std::uint32_t slot) {
  std::vector<SubCell>& tail = w.cover->tail;
  w.live_subcells -= tail.size();
  if constexpr (D == 2) {
    // A released slot keeps a small buffer for reuse; large ones go back to the heap.
    if (tail.capacity() > kKeptCoverCapacity) {
      std::vector<SubCell>().swap(tail);
    } else {
      tail.clear();
    }
  } else {
    tail.clear();
    covers_[slot].release();
  }
  w.free_covers.push_back(slot);
  if (w.free_covers.size() > 2 * kCoversPerChunk) {
    std::lock_guard<std::mutex> lock(pool_mutex_);
    const auto from = w.free_covers.end() - static_cast<std::ptrdiff_t>(kCoversPerChunk);
    // Slots that take the pool past its highest size are those of a front of live covers
    // that has shrunk beyond its usual ebb and flow (at the sweep's end): they may wait long
    // for a cell, so their kept buffers go back to the heap. The ebb and flow itself rarely
    // sets a new high, and keeps its buffers.
    if constexpr (D == 2) {
      if (pooled_covers_.size() + kCoversPerChunk > pool_high_) {
        pool_high_ = pooled_covers_.size() + kCoversPerChunk;
        for (auto id = from; id != w.free_covers.end(); ++id) {
          std::vector<SubCell>().swap(covers_[*id].tail);
        }
      }
    }
    pooled_covers_.insert(pooled_covers_.end(), from, w.free_covers.end());
    w.free_covers.erase(from, w.free_covers.end());
  }
}

}  // namespace
}  // namespace pdsgen
