// Internal to the engine: the workers: slabs, sweeps, adoption of deferred walks, progress and
// claims (SAMPLER.md, "Threads"). Member functions of Sampler, included at the end of
// sampler_engine.h, which declares them.
#pragma once

#include "sampler_engine.h"

namespace pdsgen {
namespace {

template <int D, bool V>
inline std::pair<std::int64_t, std::int64_t> Sampler<D, V>::slab_range(unsigned s) const {
  const auto cells = static_cast<std::int64_t>(cell_count_);
  return {cells * s / slab_count_, cells * (s + 1) / slab_count_};
}

// Runs task(worker, slab) for every slab on the workers (the calling thread is worker 0,
// detail::run_parts) and waits for all. A thread that cannot be started leaves its share to
// the others: the output does not depend on who does the work. A failure stops every worker
// (they throw Stopped at their next check) and is rethrown.
template <int D, bool V>
template <typename Task>
inline void Sampler<D, V>::run_workers(Task&& task) {
  stop_.store(false);
  detail::run_parts(
      threads_, slab_count_, stop_,
      [&](std::size_t slab, std::size_t worker) {
        try {
          task(workers_[worker], static_cast<unsigned>(slab));
        } catch (const Stopped&) {
        }
      },
      [&] {
        try {
          check_progress(workers_[0]);
        } catch (const Stopped&) {
        }
      });
}

// Worker 0 reports the fraction swept to the progress callback (and throws when it cancels);
// every worker stops when another has failed.
template <int D, bool V>
inline void Sampler<D, V>::check_progress(Worker& w) {
  if (stop_.load(std::memory_order_relaxed)) throw Stopped{};
  if (&w != &workers_[0] || !*progress_) return;
  const double swept = static_cast<double>(swept_.load(std::memory_order_relaxed));
  const double fraction =
      progress_base_ + progress_span_ * swept / static_cast<double>(cell_count_);
  if (!(*progress_)(fraction)) throw Error(ErrorCode::cancelled, "", "sampling was cancelled");
}

// Resolves every proposal of slab s's cells up to tau_limit_. With several workers a cell whose
// walk would leave the slab for cells open_to_all() refuses goes to the slab's deferred list
// instead (SAMPLER.md, "Threads").
template <int D, bool V>
inline void Sampler<D, V>::sweep(Worker& w, unsigned slab) {
  const auto [begin, end] = slab_range(slab);
  const Slab own{begin, end, private_layers_of(slab), &deferred_[slab]};
  own.deferred->clear();
  Index index = grid_.unflatten(begin);
  for (std::int64_t c = begin; c < end; ++c) {
    if ((c - begin) % kCellsPerProgress == 0) {
      if (c > begin) swept_.fetch_add(kCellsPerProgress, std::memory_order_relaxed);
      check_progress(w);
    }
    resolve(w, c, index, concurrent_ ? &own : nullptr);
    grid_.advance(index);
  }
  if (!concurrent_) return;
  // The slabs next to this one may be swept by now, which lets some deferred walks through.
  std::vector<std::int64_t> retry;
  retry.swap(*own.deferred);
  for (const std::int64_t c : retry) resolve(w, c, grid_.unflatten(c), &own);
  w.deferred += own.deferred->size();
  slab_swept_[slab].store(true);
  // Deferred cells hold their covers until resolved: finish them as soon as every slab next
  // to theirs is swept, not at the end of the pass.
  for (const unsigned next : {slab + slab_count_ - 1, slab, slab + 1}) adopt(w, next % slab_count_);
}

// Resolves the cells deferred in slab s once s and the slabs on either side are swept, by
// walks that may visit any cell open_to_all() allows, each visit claimed; a walk that would
// go elsewhere leaves its cell to the last pass.
template <int D, bool V>
inline void Sampler<D, V>::adopt(Worker& w, unsigned s) {
  for (const unsigned n : {s + slab_count_ - 1, s, s + 1}) {
    if (!slab_swept_[n % slab_count_].load()) return;
  }
  if (adopted_[s].exchange(true)) return;
  const Slab guest{0, 0, {0, 0}, &leftover_[s]};
  for (const std::int64_t c : deferred_[s]) resolve(w, c, grid_.unflatten(c), &guest);
}

template <int D, bool V>
inline std::pair<std::int64_t, std::int64_t> Sampler<D, V>::private_layers_of(unsigned s) const {
  const auto [begin, end] = slab_range(s);
  const std::int64_t layer = grid_.layer_cells();
  const std::int64_t margin = kSharedLayers + grid_.layer_reach();
  const std::int64_t first = (begin + layer - 1) / layer, last = end / layer;
  if (last - first < kPrivateMargins * margin) return {0, 0};
  return {first + margin, last - margin};
}

// Whether a walk from another slab may visit cell c (with a claim) during a sweep: c's slab
// has been swept, or c is no neighbour of a private cell of its slab. Reading the swept flag
// makes what the slab's worker wrote unclaimed visible.
template <int D, bool V>
inline bool Sampler<D, V>::open_to_all(std::int64_t c) const {
  const auto cells = static_cast<std::int64_t>(cell_count_);
  auto slab = static_cast<unsigned>(c * slab_count_ / cells);
  while (slab_range(slab).first > c) --slab;
  while (slab_range(slab).second <= c) ++slab;
  if (slab_swept_[slab].load()) return true;
  const auto [first, last] = private_layers_of(slab);
  const std::int64_t reach = grid_.layer_reach();
  return first >= last || !holds({first - reach, last + reach}, c / grid_.layer_cells());
}

// The last pass, once every slab is swept: resolves the cells left in slab s, with walks that
// go anywhere and a claim for every visit.
template <int D, bool V>
inline void Sampler<D, V>::resolve_deferred(Worker& w, unsigned slab) {
  const bool adopted = adopted_[slab].exchange(true);
  for (const auto* cells : {adopted ? nullptr : &deferred_[slab], &leftover_[slab]}) {
    if (!cells) continue;
    std::int64_t n = 0;
    for (const std::int64_t c : *cells) {
      if (n++ % kCellsPerProgress == 0) check_progress(w);
      resolve(w, c, grid_.unflatten(c), nullptr);
    }
  }
}

// A visit of cell m writes m and reads its neighbours, so two visits may run at once only when
// their cells are not neighbours. A worker claims m, then checks that no neighbour is
// claimed; of two neighbours claimed at once, at least one sees the other (both operations
// are sequentially consistent) and backs off. A cell's data is written only under its claim,
// and the claim's release publishes it to the next worker that claims a neighbour.
template <int D, bool V>
inline bool Sampler<D, V>::claim(std::int64_t m, const Index& im) {
  std::uint8_t free = 0;
  if (!claim_[m].compare_exchange_strong(free, 1)) return false;
  bool clear = true;
  grid_.for_each_neighbour(m, im, [&](std::int64_t j, const std::array<double, D>&) {
    clear = clear && (j == m || claim_[j].load() == 0);
  });
  if (!clear) claim_[m].store(0, std::memory_order_release);
  return clear;
}

// After a clash: let the neighbour's visit finish.
template <int D, bool V>
inline void Sampler<D, V>::back_off(Worker& w) {
  ++w.clashes;
  if (stop_.load(std::memory_order_relaxed)) throw Stopped{};
  std::this_thread::yield();
}

}  // namespace
}  // namespace pdsgen
