// Internal to the engine: visits: the proposals a locally earliest cell (or part) resolves, and
// what a kept point does. Member functions of Sampler, included at the end of sampler_engine.h,
// which declares them.
#pragma once

#include "sampler_engine.h"

namespace pdsgen {
namespace {

// Resolves proposals of cell m, a local minimum of time, for as long as it stays one: the
// neighbours do not change meanwhile, so one gather serves them all.
//
// Each proposal draws its random numbers from its own stream, keyed by the seed, the cell and
// the proposal's time. What a proposal does is a function of the points kept before its time
// (which any valid order has kept by then, and no others) and of its stream, so the output
// does not depend on the order in which cells are resolved: the points of a saturated run
// with time <= tau are exactly the output of the same seed stopped at tau. Visits and prunes
// are order-free too: a visit is a maximal run of a cell's proposals with no neighbour
// proposal between them, and a prune removes whatever the balls of the points kept so far
// contain, however the points are grouped.
template <int D, bool V>
inline void Sampler<D, V>::visit(Worker& w, std::int64_t m, const Index& im, std::int64_t rival,
                                 double rival_time) {
  if (++w.visits % kVisitsPerProgress == 0) check_progress(w);
  if constexpr (V) {
    visit_parts(w, m, im, rival, rival_time);
  } else {
    // Only points kept since the cover was last pruned can drop more of it. m is locally
    // earliest, so every point kept before its pending proposal is among the images.
    const bool fresh_cell = state_[m] == kFresh;
    std::size_t fresh = 0;
    std::size_t count = fresh_cell ? gather<false>(w, m, im, kInfinity, fresh)
                                   : gather<true>(w, m, im, stored_seen(state_[m]), fresh);
    // The stream of the pending proposal; a proposal that prune() leaves in place continues it.
    const std::uint64_t key = streams_.cell_key(m);
    double drawn = time_of(m);
    SplitMix64 rng = detail::ProposalStreams::at(key, drawn);
    if (!fresh_cell) {
      load_cover(w, state_[m]);
      if (!prune(w, m, fresh, count, rng)) return;
    }
    while (within_limit(time_of(m)) && earlier(m, time_of(m), rival, rival_time)) {
      if (time_of(m) != drawn) {
        drawn = time_of(m);
        rng = detail::ProposalStreams::at(key, drawn);
      }
      if (!propose(w, m, im, m, count, rng)) return;
    }
    // Still active, with a cover (a fresh cell that made no proposal has none).
    if (state_[m] != kFresh) store_cover(w, state_[m]);
  }
}

// With a map (SAMPLER.md, "Parts"): resolves the proposals of cell m's parts in time order
// (ties to the lower part) for as long as m stays locally earliest; m's time is always its
// earliest part's. A part is resolved as a cell is without a map, by run_part().
template <int D, bool V>
inline void Sampler<D, V>::visit_parts(Worker& w, std::int64_t m, const Index& im,
                                       std::int64_t rival, double rival_time) {
  const std::uint32_t first = first_part_[m];
  const int level = part_level_[m];
  if (level == 0) {
    run_part(w, m, im, 0, 0, {kInfinity, 1}, rival, rival_time);
    set_time(m, part_time_[first]);
    return;
  }
  const std::uint32_t parts = std::uint32_t{1} << (D * level);
  for (;;) {
    // The earliest part and the one after it.
    std::uint32_t p = 0, next = parts;
    double tp = part_time_[first], tnext = kInfinity;
    for (std::uint32_t q = 1; q < parts; ++q) {
      const double t = part_time_[first + q];
      if (t < tp) {
        tnext = tp;
        next = p;
        tp = t;
        p = q;
      } else if (t < tnext) {
        tnext = t;
        next = q;
      }
    }
    if (!within_limit(tp) || !earlier(m, tp, rival, rival_time)) {
      set_time(m, tp);
      return;
    }
    run_part(w, m, im, level, p, {tnext, next}, rival, rival_time);
    // Only p's time changed. When the cell cannot go on, its time is the earlier of p's and
    // the next part's, and needs no scan.
    const double t = part_time_[first + p];
    const double earliest = std::min(t, tnext);
    if (!within_limit(earliest) || !earlier(m, earliest, rival, rival_time)) {
      set_time(m, earliest);
      return;
    }
  }
}

// Resolves proposals of part p of cell m for as long as it stays earlier than the cell's other
// parts (the earliest of which is `after`: time and part) and the cell stays locally earliest:
// meanwhile nothing near it changes, so one gather serves them all.
template <int D, bool V>
inline void Sampler<D, V>::run_part(Worker& w, std::int64_t m, const Index& im, int level,
                                    std::uint32_t p, std::pair<double, std::uint32_t> after,
                                    std::int64_t rival, double rival_time) {
  const std::uint32_t u = first_part_[m] + p;
  // The part's frame, its box as parts_bounds() takes it.
  for (int a = 0; a < D; ++a) {
    w.side[a] = side_[a] * kLevelSize[level];
    w.part_lo[a] = static_cast<double>(detail::part_index(p, level, a)) * w.side[a];
    w.origin[a] = static_cast<double>(im[a]) * side_[a] + w.part_lo[a];
  }
  w.volume = cell_volume_ * kLevelMeasure[level];
  w.mask = &part_mask(level);
  w.r_lo = part_r_[u].first;
  w.r_hi = part_r_[u].second;
  w.part = u;
  w.eager_levels = eager_levels(level);
  const bool fresh_part = state_[u] == kFresh;
  std::size_t fresh = 0;
  std::size_t count;
  if (fresh_part) {
    count = cut_ ? gather_part<false, true>(w, m, im, kInfinity, fresh)
                 : gather_part<false, false>(w, m, im, kInfinity, fresh);
  } else {
    const double seen = stored_seen(state_[u]);
    count = cut_ ? gather_part<true, true>(w, m, im, seen, fresh)
                 : gather_part<true, false>(w, m, im, seen, fresh);
  }
  const std::uint64_t key = streams_.part_key(m, p, level);
  double drawn = part_time_[u];
  SplitMix64 rng = detail::ProposalStreams::at(key, drawn);
  if (!fresh_part) {
    load_cover(w, state_[u]);
    if (!prune(w, u, fresh, count, rng)) return;
  }
  const auto ahead = [&](double t) {
    return t < after.first || (t == after.first && p < after.second);
  };
  while (within_limit(part_time_[u]) && earlier(m, part_time_[u], rival, rival_time) &&
         ahead(part_time_[u])) {
    if (part_time_[u] != drawn) {
      drawn = part_time_[u];
      rng = detail::ProposalStreams::at(key, drawn);
    }
    if (!propose(w, m, im, u, count, rng)) return;
  }
  if (state_[u] != kFresh) store_cover(w, state_[u]);
}

// Resolves the next proposal of unit u (cell m, or one of its parts); returns whether the unit
// is still active.
template <int D, bool V>
inline bool Sampler<D, V>::propose(Worker& w, std::int64_t m, const Index& im, std::int64_t u,
                                   std::size_t& count, SplitMix64& rng) {
  ++w.darts;
  const std::uint32_t tag = state_[u];
  // The sub-cell the dart lands in: the whole cell, a box of the mask or one of the tail.
  SubCell hit{};
  std::size_t tail_hit = kNoTail;
  if (tag != kFresh) {
    const Cover& cover = *w.cover;
    const std::vector<SubCell>& tail = cover.tail;
    const std::uint64_t boxes = cover.boxes;
    const double mask_measure = static_cast<double>(boxes) * kLevelMeasure[kMaskLevel];
    assert(cover.measure > 0 && (boxes > 0 || !tail.empty()));
    double r = rng.uniform() * cover.measure;
    if (r < mask_measure || tail.empty()) {
      // r / box measure is uniform on [0, boxes): the box is the k-th one set.
      const std::uint64_t k = std::min(static_cast<std::uint64_t>(r * Mask::kBoxes), boxes - 1);
      hit = box(Mask::select_bit(cover.mask, k));
    } else {
      r -= mask_measure;
      tail_hit = tail.size() - 1;
      for (std::size_t s = 0; s < tail.size(); ++s) {
        r -= kLevelMeasure[tail[s].level];
        if (r < 0) {
          tail_hit = s;
          break;
        }
      }
      hit = tail[tail_hit];
    }
  }
  std::array<double, D> local;
  const double size = kLevelSize[hit.level];
  const std::array<double, D>& side = frame_side(w);
  for (int a = 0; a < D; ++a) local[a] = (hit.corner(a) + size * rng.uniform()) * side[a];

  bool kept;
  if constexpr (V) {
    // r of the dart at the coordinates it would be returned with; none where the density is 0.
    const std::array<double, 3> x = to_box(w, im, local);
    const double rx = field_->radius_at(x.data());
    kept = rx != kInfinity && !covers_point(local, rx, w.images.data(), count) &&
           keep(w, m, u, x, rx, count);
  } else {
    kept = !covers_point(local, 0, w.images.data(), count) &&
           keep(w, m, u, to_box(w, im, local), 0, count);
  }
  if (kept) return refine_after_keep(w, m, im, u, count, rng);

  // Wasted dart: refine the hit sub-cell and draw the next proposal on the new cover.
  std::uint32_t slot = tag;
  if (tag == kFresh) {
    slot = activate(w, u, count);
    // The box the dart fell in, unless one ball contains it (then the mask has dropped it).
    const std::uint32_t index = frame_mask(w).box_of(local.data());
    hit = box(index);
  }
  Cover& cover = *w.cover;
  std::vector<SubCell>& tail = cover.tail;
  std::uint64_t* mask = cover.mask;
  bool refine = true;
  if (hit.level == kMaskLevel) {
    const std::uint32_t index = box_index(hit);
    const std::uint64_t bit = std::uint64_t{1} << (index % 64);
    refine = (mask[index / 64] & bit) != 0;
    mask[index / 64] &= ~bit;
  } else {
    tail[tail_hit] = tail.back();
    tail.pop_back();
    --w.live_subcells;
  }
  if (refine) {
    if (hit.level < kMaxLevel) {
      split(w, hit, w.images.data(), count, V ? w.eager_levels : kEagerLevels, tail);
    } else {
      ++w.dropped;
    }
  }
  const double measure = update_measure(cover);
  if (measure == 0) {
    finish(w, u, slot);
    return false;
  }
  advance_time(u, measure * frame_volume(w), rng);
  return true;
}

// The box coordinates that a point at `local` in cell im (with a map, in the part w visits) is
// returned with.
template <int D, bool V>
inline std::array<double, 3> Sampler<D, V>::to_box(const Worker& w, const Index& im,
                                                   const std::array<double, D>& local) const {
  std::array<double, 3> x{};
  for (int a = 0; a < D; ++a) {
    x[a] = frame_origin(w, im, a) + local[a];
    // The last cell's far face rounds to the extent; the box is half-open.
    if (x[a] >= extent_[a]) x[a] = std::nextafter(extent_[a], 0.0);
    if (x[a] < 0) x[a] = 0;
  }
  return x;
}

// Keeps the proposal at box coordinates x (with a map, of radius rx) of unit u in cell m unless
// the check on the returned coordinates finds a neighbour it conflicts with (rounding; see the
// header). Returns whether it was kept.
template <int D, bool V>
inline bool Sampler<D, V>::keep(Worker& w, std::int64_t m, std::int64_t u,
                                const std::array<double, 3>& x, double rx, std::size_t count) {
  for (std::size_t n = 0; n < count; ++n) {
    const double* p = position(w.images[n].point);
    // box_distance2()'s kernel, inline with the dimension fixed.
    const double d2 = detail::point_distance2(D, params_.extent, periodic_, x.data(), p);
    if constexpr (V) {
      const double r = reach(rx, w.images[n].r);
      if (d2 < r * r) return false;
    } else if (d2 < radius2_) {
      return false;
    }
  }
  const std::uint32_t point = new_point(w);
  PointBlock<D, V>& b = block(point);
  const std::size_t k = offset(point);
  for (int a = 0; a < D; ++a) b.x[k * D + a] = x[a];
  b.time[k] = unit_time(u);
  // A unit keeps its points in time order (each of its lists is newest first).
  std::uint32_t& head = point_list(w, m, u, x.data(), rx);
  assert(head == kNoPoint || block(head).time[offset(head)] < unit_time(u));
  b.next[k] = head;
  head = point;
  if constexpr (V) {
    w.last_kept = point;
    b.r[k] = rx;
    // gather_part() relies on this: a point lies in its part's box up to the margin.
    assert([&] {
      for (int a = 0; a < D; ++a) {
        if (!(x[a] >= w.origin[a] - part_margin_[a] &&
              x[a] <= w.origin[a] + w.side[a] + part_margin_[a])) {
          return false;
        }
      }
      return true;
    }());
    // The part now holds a point, and the cell's bound of its points' r may rise.
    {
      const std::uint32_t bit = static_cast<std::uint32_t>(u) - first_part_[m];
      occupied_[m * kPartWords + (bit >> 6)] |= std::uint64_t{1} << (bit & 63);
    }
    cell_rmax_[m] = std::max(cell_rmax_[m], float_above(rx));
  }
  return true;
}

// After unit u of cell m kept a point (the head of its list): the point joins the images, the
// cover loses what its ball contains (a fresh unit gets its first cover), and the next proposal
// follows at the rate of what is left. Returns whether the unit is still active.
template <int D, bool V>
inline bool Sampler<D, V>::refine_after_keep(Worker& w, std::int64_t m, const Index& im,
                                             std::int64_t u, std::size_t& count, SplitMix64& rng) {
  // Without a map u is m, and its list's head (indexed by u, the uniform 3D engine took 0.5 %
  // more instructions); with one the point may head an octant's list (point_list()).
  const std::uint32_t point = V ? w.last_kept : head_[m];
  const double* p = position(point);
  Image& image = w.images[count++];
  for (int a = 0; a < D; ++a) image.x[a] = p[a] - frame_origin(w, im, a);
  if constexpr (V) image.r = block(point).r[offset(point)];
  image.point = point;
  std::uint32_t slot = state_[u];
  if (slot == kFresh) {
    slot = activate(w, u, count);
  } else {
    clear_ball(w, *w.cover, image);
    std::vector<SubCell>& tail = w.cover->tail;
    std::size_t kept = 0;
    for (const SubCell& s : tail) {
      if (!covers_subcell(w, s, &image, 1)) tail[kept++] = s;
    }
    shrink_tail(w, tail, kept);
  }
  // Every point kept up to this one was tested against this cover: at a visit's start
  // (prune) or when it was kept here.
  w.cover->seen = unit_time(u);
  const double measure = update_measure(*w.cover);
  if (measure == 0) {
    finish(w, u, slot);
    return false;
  }
  advance_time(u, measure * frame_volume(w), rng);
  return true;
}

}  // namespace
}  // namespace pdsgen
