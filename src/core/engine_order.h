// Internal to the engine: the resolution order: walks to a locally earliest cell (SAMPLER.md,
// "Resolution", "Local order"). Member functions of Sampler, included at the end of
// sampler_engine.h, which declares them.
#pragma once

#include "sampler_engine.h"

namespace pdsgen {
namespace {

// Resolves every proposal of cell c that falls before the time limit. The path holds the
// walk from c towards a local minimum; after resolving one we step back one cell, whose
// neighbourhood changed only in that minimum's time, instead of walking again from c. With
// several workers the times read outside a claim may be stale (a cell's time only grows), so
// the choice is checked again under the claim.
//
// `own`, during a sweep with several workers: the slab being swept, or a guest with no cells of
// its own (adopt). The walk then goes only where open_to_all() allows outside the slab, and a
// visit skips the claim only on the slab's private cells (SAMPLER.md, "Threads").
template <int D, bool V>
inline void Sampler<D, V>::resolve(Worker& w, std::int64_t c, const Index& ic, const Slab* own) {
  // The path as a length over w.path's storage, which only grows: no call per step.
  std::size_t length = 0;
  push_step(w.path, length, {c, ic});
  while (length > 0) {
    const std::int64_t m = w.path[length - 1].cell;
    const Index im = w.path[length - 1].index;
    // One reading of m's time for the whole step: another worker may change it meanwhile.
    const double tm = time_of(m);
    if (!within_limit(tm)) {
      --length;
      continue;
    }
    std::int64_t rival;
    double rival_time;
    find_rival(m, im, tm, rival, rival_time);
    ++w.scans;
    if (!earlier(m, tm, rival, rival_time)) {
      // m's time is finite, so a later rival exists (ties go to the lower index).
      assert(rival >= 0);
      if (own && !own->holds(rival) && !open_to_all(rival)) {
        // Another slab's cell, which its own sweep may be visiting without a claim.
        own->deferred->push_back(c);
        return;
      }
      push_step(w.path, length, {rival, grid_.unflatten(rival)});
      continue;
    }
    // Only the worker sweeping its slab reads or writes a private cell.
    const bool alone = own && holds(own->private_layers, m / grid_.layer_cells());
    if (concurrent_ && !alone) {
      if (!claim(m, im)) {
        back_off(w);
        continue;
      }
      // Under the claim nobody else changes m or its neighbours: read them again.
      const double held = time_of(m);
      find_rival(m, im, held, rival, rival_time);
      const bool ready = within_limit(held) && earlier(m, held, rival, rival_time);
      if (ready) visit(w, m, im, rival, rival_time);
      release(m);
      if (!ready) continue;
    } else {
      visit(w, m, im, rival, rival_time);
    }
    if (length > 1) --length;
  }
}

// The earliest of the times at time[offsets[n]], n < count, and the first offset (in offsets'
// order) that holds it; offset 0 when every time is infinite.
inline void earliest_time(const std::atomic<double>* time, const std::int64_t* offsets,
                          std::size_t count, double& best, std::int64_t& best_delta) {
  best = kInfinity;
  best_delta = 0;
  for (std::size_t n = 0; n < count; ++n) {
    const double t = time[offsets[n]].load(std::memory_order_relaxed);
    const bool less = t < best;
    best = less ? t : best;
    best_delta = less ? offsets[n] : best_delta;
  }
}

#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
// The same for N times (the 3^D - 1 neighbours of a cell whose neighbourhood reaches one cell
// along every axis), two at a time: the minimum by a tree of minima, whose dependency chains
// are a few steps long (the scan's is N), then the first position that holds it. Minima of
// times are exact (no NaN; no -0), so the order of the tree changes nothing.
template <std::size_t N>
inline void earliest_time_pairs(const std::atomic<double>* time, const std::int64_t* offsets,
                                double& best, std::int64_t& best_delta) {
  static_assert(N % 2 == 0 && N <= 64, "pairs of times, one bit each in a 64-bit word");
  constexpr std::size_t kPairs = N / 2;
  __m128d pair[kPairs];
#pragma GCC unroll 32
  for (std::size_t i = 0; i < kPairs; ++i) {
    pair[i] = _mm_set_pd(time[offsets[2 * i + 1]].load(std::memory_order_relaxed),
                         time[offsets[2 * i]].load(std::memory_order_relaxed));
  }
  constexpr std::size_t kChains = kPairs < 4 ? kPairs : 4;
  __m128d least[kChains];
  for (std::size_t i = 0; i < kChains; ++i) least[i] = pair[i];
#pragma GCC unroll 32
  for (std::size_t i = kChains; i < kPairs; ++i) {
    least[i % kChains] = _mm_min_pd(least[i % kChains], pair[i]);
  }
  for (std::size_t width = kChains; width > 1; width = (width + 1) / 2) {
    for (std::size_t i = 0; i + (width + 1) / 2 < width; ++i) {
      least[i] = _mm_min_pd(least[i], least[i + (width + 1) / 2]);
    }
  }
  const __m128d both = _mm_min_pd(least[0], _mm_unpackhi_pd(least[0], least[0]));
  best = _mm_cvtsd_f64(both);
  const __m128d wanted = _mm_unpacklo_pd(both, both);
  std::uint64_t at = 0;
#pragma GCC unroll 32
  for (std::size_t i = 0; i < kPairs; ++i) {
    at |= static_cast<std::uint64_t>(_mm_movemask_pd(_mm_cmpeq_pd(pair[i], wanted))) << (2 * i);
  }
  best_delta = best == kInfinity ? 0 : offsets[__builtin_ctzll(at)];
}
#endif

// The earliest neighbour of m (not m itself), ties broken by cell index. Interior cells take a
// branchless scan of times alone; only an exact tie with m needs the index order.
template <int D, bool V>
inline void Sampler<D, V>::find_rival(std::int64_t m, const Index& im, double tm,
                                      std::int64_t& rival, double& rival_time) const {
  if (grid_.interior(im)) {
    const std::atomic<double>* time = time_.get() + m;
    const std::vector<std::int64_t>& offsets = grid_.flat_offsets();
    double best;
    std::int64_t best_delta;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    constexpr std::size_t kAdjacent = detail::CellGrid<D>::kAdjacent;
    if (grid_.adjacent_only()) {
      assert(offsets.size() == kAdjacent);
      earliest_time_pairs<kAdjacent>(time, offsets.data(), best, best_delta);
    } else {
      earliest_time(time, offsets.data(), offsets.size(), best, best_delta);
    }
#else
    earliest_time(time, offsets.data(), offsets.size(), best, best_delta);
#endif
    if (best != tm) {
      rival = m + best_delta;
      rival_time = best;
      return;
    }
  }
  find_rival_by_index(m, im, rival, rival_time);
}

// find_rival() for cells whose neighbourhood wraps or crosses the box, and exact ties with m:
// every neighbour, ties to the lower index. Kept out of line, so that the interior scan inlines
// into resolve().
template <int D, bool V>
[[gnu::noinline]] void Sampler<D, V>::find_rival_by_index(std::int64_t m, const Index& im,
                                                          std::int64_t& rival,
                                                          double& rival_time) const {
  rival = -1;
  rival_time = kInfinity;
  const auto consider = [&](std::int64_t j) {
    const double t = time_of(j);
    if (t < rival_time || (t == rival_time && j < rival)) {
      rival = j;
      rival_time = t;
    }
  };
  if (grid_.for_each_adjacent_wrapped(im, consider)) return;
  grid_.for_each_neighbour(m, im,
                           [&](std::int64_t j, const std::array<double, D>&) { consider(j); });
}

}  // namespace
}  // namespace pdsgen
