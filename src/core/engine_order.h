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

// The earliest neighbour of m (not m itself), ties broken by cell index. Interior cells take a
// branchless scan of times alone; only an exact tie with m needs the index order.
template <int D, bool V>
inline void Sampler<D, V>::find_rival(std::int64_t m, const Index& im, double tm,
                                      std::int64_t& rival, double& rival_time) const {
  if (grid_.interior(im)) {
    const std::atomic<double>* time = time_.get() + m;
    double best = kInfinity;
    std::int64_t best_delta = 0;
    for (std::int64_t delta : grid_.flat_offsets()) {
      const double t = time[delta].load(std::memory_order_relaxed);
      const bool less = t < best;
      best = less ? t : best;
      best_delta = less ? delta : best_delta;
    }
    if (best != tm) {
      rival = m + best_delta;
      rival_time = best;
      return;
    }
  }
  rival = -1;
  rival_time = kInfinity;
  grid_.for_each_neighbour(m, im, [&](std::int64_t j, const std::array<double, D>&) {
    const double t = time_of(j);
    if (t < rival_time || (t == rival_time && j < rival)) {
      rival = j;
      rival_time = t;
    }
  });
}

}  // namespace
}  // namespace pdsgen
