// Internal to the engine: the covers: pruning by new balls, thinning, the first cover and the
// splits of sub-cells hit by wasted darts (SAMPLER.md, "Covers", "Exactness"). Member functions of
// Sampler, included at the end of sampler_engine.h, which declares them.
#pragma once

#include "sampler_engine.h"

namespace pdsgen {
namespace {

// Drops the sub-cells of unit u's cover that a single ball now contains (points kept since
// the cover was last refined). The pending proposal was drawn on the old cover: it falls in
// the dropped part with probability |dropped| / |old|, and then it is a wasted dart (exact
// thinning). Returns whether the unit is still active. `count` is the number of gathered
// images (every ball that reaches the unit), fresh ones included.
template <int D, bool V>
inline bool Sampler<D, V>::prune(Worker& w, std::int64_t u, std::size_t fresh, std::size_t count,
                                 SplitMix64& rng) {
  const std::uint32_t slot = state_[u];
  Cover& cover = *w.cover;
  cover.seen = unit_time(u);
  if (fresh == 0) return true;
  for (std::size_t n = 0; n < fresh; ++n) clear_ball(w, cover, w.fresh_images[n]);
  std::vector<SubCell>& tail = cover.tail;
  std::size_t kept = 0;
  for (const SubCell& s : tail) {
    if (!covers_subcell(w, s, w.fresh_images.data(), fresh)) tail[kept++] = s;
  }
  shrink_tail(w, tail, kept);
  const double old_measure = cover.measure;
  double measure = update_measure(cover);
  if constexpr (kEagerGate != 0) {
    if (cover.boxes != 0 && cover.boxes <= eager_gate(w) && split_corner_covered(w, cover, count)) {
      measure = update_measure(cover);
    }
  } else {
    (void)count;
  }
  if (measure == old_measure) return true;
  if (measure == 0) {
    finish(w, u, slot);
    return false;
  }
  thin(w, u, old_measure, measure, rng);
  return true;
}

// The pending proposal of unit u was drawn on a cover of volume old_measure that has shrunk to
// new_measure: it lands in the removed part with probability 1 - new/old, is then wasted,
// and the next proposal follows at rate new_measure.
template <int D, bool V>
inline void Sampler<D, V>::thin(Worker& w, std::int64_t u, double old_measure, double new_measure,
                                SplitMix64& rng) {
  if (new_measure < old_measure && rng.uniform() * old_measure >= new_measure) {
    ++w.darts;
    advance_time(u, new_measure * frame_volume(w), rng);
  }
}

// Gives fresh unit u its first cover: the mask of boxes that no single ball of the `count`
// gathered points contains, and an empty tail.
template <int D, bool V>
inline std::uint32_t Sampler<D, V>::activate(Worker& w, std::int64_t u, std::size_t count) {
  const std::uint32_t slot = acquire_cover(w);
  state_[u] = slot;
  if constexpr (D == 2) {
    w.cover = &covers_[slot];
  } else {
    w.cover = &w.unpacked;
  }
  Cover& cover = *w.cover;
  for (std::uint64_t& word : cover.mask) word = Mask::kFullWord;
  cover.tail.clear();
  if constexpr (V) cover.r_lo = w.r_lo;
  for (std::size_t n = 0; n < count; ++n) clear_ball(w, cover, w.images[n]);
  // u is locally earliest: every point kept before its proposal is among the images.
  cover.seen = unit_time(u);
  return slot;
}

// Splits the boxes left in the mask whose 2^D corners the gathered balls all cover (no single
// ball contains them, or the mask would have dropped them) as a wasted dart in them would, and
// returns whether there were any. Such a box is mostly covered by several balls together, and
// late in a cell's life most wasted darts land in one. Early on a ball kept later usually drops
// the box for nothing, so prune() calls this only once a mask is down to a few boxes
// (SAMPLER.md, "Covers"). No second level (budget 0): children with covered corners go to the
// tail, where later balls drop many of them, rather than being split at once. With a map the
// unit is a part, its mask in the part's frame, and a corner counts as covered within
// reach(r_lo, r(y)) of the part's bound, as clear_ball() takes a ball: this only picks which
// boxes to split; split() decides what to drop with its own bounds.
template <int D, bool V>
inline bool Sampler<D, V>::split_corner_covered(Worker& w, Cover& cover, std::size_t count) {
  const Mask& mask = frame_mask(w);
  if constexpr (V) {
    if (cover.r_lo == kInfinity) return false;
  }
  typename Mask::Corners corners;
  if (!mask.begin_corners(cover.mask, corners)) return false;
  for (std::size_t n = 0; n < count; ++n) {
    double limit2 = radius2_;
    if constexpr (V) {
      const double r = reach(cover.r_lo, w.images[n].r);
      limit2 = r * r;
    }
    mask.add_corners(corners, w.images[n].x.data(), limit2);
  }
  std::uint64_t covered[kMaskWords];
  if (!Mask::corner_boxes(corners, cover.mask, covered)) return false;
  for (int word = 0; word < kMaskWords; ++word) {
    for (std::uint64_t bits = covered[word]; bits != 0; bits &= bits - 1) {
      const int bit = __builtin_ctzll(bits);
      cover.mask[word] &= ~(std::uint64_t{1} << bit);
      split(w, box(static_cast<std::uint32_t>(64 * word + bit)), w.images.data(), count, 0,
            cover.tail);
    }
  }
  return true;
}

// Recounts the cover's boxes and its volume, in cell volumes, from its mask and tail.
template <int D, bool V>
inline double Sampler<D, V>::update_measure(Cover& cover) {
  const int boxes = Mask::count(cover.mask);
  assert(boxes <= Mask::kBoxes);
  cover.boxes = static_cast<std::uint32_t>(boxes);
  double measure = boxes * kLevelMeasure[kMaskLevel];
  for (const SubCell& s : cover.tail) measure += kLevelMeasure[s.level];
  cover.measure = measure;
  return measure;
}

// Splits `parent` into its 2^D children. A child inside one ball is dropped; a child with a
// free corner holds free space and is kept; a child whose corners are all covered, but by no
// single ball, is likely covered by several balls together and is split again at once (up to
// `budget` more levels) rather than waiting for a wasted dart to land in it, which is where
// most darts of a plain implementation go. Only the balls that reach into `parent` are
// passed on to its children.
template <int D, bool V>
inline void Sampler<D, V>::split(Worker& w, const SubCell& parent, const Image* images,
                                 std::size_t count, int budget, std::vector<SubCell>& cover) {
  ++w.splits;
  const int level = parent.level + 1;
  const double half = kLevelSize[level];
  Image* near = w.scratch.data() + scratch_slot(level) * w.images.size();
  // With a map: the bounds of r over the parent, and each child's lower bound (SubCell::r_lo).
  [[maybe_unused]] std::pair<double, double> parent_bounds;
  [[maybe_unused]] std::array<SubCell, (1 << D)> children;
  if constexpr (V) {
    for (int child = 0; child < (1 << D); ++child) {
      SubCell& s = children[child];
      s.level = static_cast<std::uint32_t>(level);
      for (int a = 0; a < D; ++a) s.lo[a] = parent.lo[a] + ((child >> a) & 1) * child_step(level);
    }
    split_bounds(w, parent, children, parent_bounds);
  }
  const std::array<double, D>& side = frame_side(w);
  double parent_lo[D], parent_hi[D];
  for (int a = 0; a < D; ++a) {
    parent_lo[a] = parent.corner(a) * side[a];
    parent_hi[a] = (parent.corner(a) + 2 * half) * side[a];
  }
  std::size_t near_count = 0;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
  // x and y side by side: the same gaps and squares, summed in the same order.
  const __m128d lo_xy = _mm_loadu_pd(parent_lo), hi_xy = _mm_loadu_pd(parent_hi);
#endif
  for (std::size_t n = 0; n < count; ++n) {
    double near2 = 0;
    int a = 0;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    near2 = box_gap2_xy(_mm_loadu_pd(images[n].x.data()), lo_xy, hi_xy);
    a = 2;
#endif
    for (; a < D; ++a) {
      const double d =
          larger(larger(parent_lo[a] - images[n].x[a], images[n].x[a] - parent_hi[a]), 0.0);
      near2 += d * d;
    }
    // Only a ball that some point of the parent can conflict in matters to its children.
    double reach2 = radius2_;
    if constexpr (V) {
      const double r = reach(parent_bounds.second, images[n].r);
      reach2 = r * r;
    }
    // Copied in any case and counted when near, without a branch (as in gather_part).
    near[near_count] = images[n];
    near_count += near2 < reach2;
  }
  // The children's corners form a 3^D lattice with coordinates grid[a][digit]. For every
  // ball, without branches: which lattice points it covers, and which children it contains
  // (farthest corner inside).
  double grid[D][3];
  for (int a = 0; a < D; ++a) {
    for (int digit = 0; digit < 3; ++digit) {
      grid[a][digit] = (parent.corner(a) + digit * half) * side[a];
    }
  }
  std::uint32_t covered = 0;  // bit k: lattice point k is covered
  std::uint32_t inside = 0;   // bit c: child c lies inside one ball
  std::uint32_t* ball_covers = w.lattice_masks.data() + scratch_slot(level) * w.images.size();
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
  // With a map, the bounds of children 2 r and 2 r + 1 side by side (see below).
  [[maybe_unused]] __m128d child_lo[1 << (D - 1)];
  if constexpr (V) {
    for (int rest = 0; rest < (1 << (D - 1)); ++rest) {
      child_lo[rest] = _mm_set_pd(children[2 * rest + 1].r_lo, children[2 * rest].r_lo);
    }
  }
#endif
  for (std::size_t n = 0; n < near_count; ++n) {
    // With a map a lattice point counts as covered within the ball of the parent's lower bound
    // (a heuristic, and a necessary condition for the pair test: a smaller ball only skips
    // pairs), and a child as inside with its own bound.
    double lattice2 = radius2_;
    if constexpr (V) {
      const double r = reach(parent_bounds.first, near[n].r);
      lattice2 = r * r;
    }
    std::uint32_t mine = 0;  // the lattice points this ball covers
    double d2[D][3];
    for (int a = 0; a < D; ++a) {
      for (int digit = 0; digit < 3; ++digit) {
        const double d = grid[a][digit] - near[n].x[a];
        d2[a][digit] = d * d;
      }
    }
    // Lattice point k = i + 3 j (+ 9 l) at squared distance (d2x[i] + d2y[j]) (+ d2z[l]): the
    // nine x-y sums once, then a flat loop over the planes (the same sums, so the same bits,
    // as adding the axes per point). With SSE2 two points at a time: the same additions and
    // comparisons, lane by lane; the tenth lane (+inf) covers nothing.
    alignas(16) double xy[10];
    for (int j = 0; j < 3; ++j) {
      for (int i = 0; i < 3; ++i) xy[3 * j + i] = d2[0][i] + d2[1][j];
    }
    xy[9] = kInfinity;
    constexpr int kPlanes = D == 2 ? 1 : 3;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    const __m128d limit = _mm_set1_pd(lattice2);
    for (int l = 0; l < kPlanes; ++l) {
      const __m128d z = _mm_set1_pd(D == 2 ? 0.0 : d2[D - 1][l]);
      for (int k = 0; k < 10; k += 2) {
        const __m128d sum = D == 2 ? _mm_load_pd(xy + k) : _mm_add_pd(_mm_load_pd(xy + k), z);
        const auto bits = static_cast<std::uint32_t>(_mm_movemask_pd(_mm_cmplt_pd(sum, limit)));
        mine |= bits << (9 * l + k);
      }
    }
#else
    for (int l = 0; l < kPlanes; ++l) {
      for (int k = 0; k < 9; ++k) {
        const double sum = D == 2 ? xy[k] : xy[k] + d2[D - 1][l];
        mine |= static_cast<std::uint32_t>(sum < lattice2) << (9 * l + k);
      }
    }
#endif
    covered |= mine;
    ball_covers[n] = mine;
    // A child's farthest corner: per axis the larger of its two faces' squared distances.
    alignas(16) double far[D][2];
    for (int a = 0; a < D; ++a) {
      for (int bit = 0; bit < 2; ++bit) far[a][bit] = larger(d2[a][bit], d2[a][bit + 1]);
    }
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    // Children 2 r and 2 r + 1 (x bit 0 and 1) side by side. Without a map one limit for all;
    // with one each child's own: cover_limit()'s max or mean of the child's bound and this
    // ball's r, squared and reduced, lane by lane (the same bits).
    const __m128d along_x = _mm_load_pd(far[0]);
    for (int rest = 0; rest < (1 << (D - 1)); ++rest) {
      __m128d limit = _mm_set1_pd(cover_limit2_);
      if constexpr (V) {
        const __m128d ry = _mm_set1_pd(near[n].r);
        const __m128d r = sum_rule_ ? _mm_mul_pd(_mm_set1_pd(0.5), _mm_add_pd(child_lo[rest], ry))
                                    : _mm_max_pd(ry, child_lo[rest]);
        limit = _mm_mul_pd(_mm_mul_pd(r, r), _mm_set1_pd(1.0 - kCoverMargin));
      }
      __m128d sum = _mm_add_pd(along_x, _mm_set1_pd(far[1][rest & 1]));
      if constexpr (D == 3) sum = _mm_add_pd(sum, _mm_set1_pd(far[D - 1][rest >> 1]));
      const auto bits = static_cast<std::uint32_t>(_mm_movemask_pd(_mm_cmplt_pd(sum, limit)));
      inside |= bits << (2 * rest);
    }
    continue;
#endif
    for (int child = 0; child < (1 << D); ++child) {
      double far2 = 0;
      for (int a = 0; a < D; ++a) far2 += far[a][(child >> a) & 1];
      double limit2 = cover_limit2_;
      if constexpr (V) limit2 = cover_limit(children[child], near[n]);
      inside |= static_cast<std::uint32_t>(far2 < limit2) << child;
    }
  }
  // With a map in 2D the children that join the tail are appended together (in child order,
  // those before a child split again first): one allocation for what push_back's doubling may
  // take two or three. Without a map and in 3D (one working tail per worker) it measured a
  // few more instructions and saved nothing.
  [[maybe_unused]] int joining[1 << D];
  int joins = 0;
  const auto append = [&] {
    if constexpr (V && D == 2) {
      reserve_tail(cover, static_cast<std::size_t>(joins));
      // The children as made above, with their bounds (push_child() would make them again).
      for (int k = 0; k < joins; ++k) cover.push_back(children[joining[k]]);
      w.live_subcells += static_cast<std::uint64_t>(joins);
      joins = 0;
    }
  };
  for (int child = 0; child < (1 << D); ++child) {
    if ((inside >> child) & 1) continue;
    if constexpr (V) {
      // The density is 0 on the whole child: no dart there can be kept.
      if (children[child].r_lo == kInfinity) continue;
    }
    const bool all_covered = (covered & kChildCorners[child]) == kChildCorners[child];
    if (all_covered && inside_two_balls(w, parent, child, V ? children[child] : parent, near,
                                        ball_covers, near_count)) {
      continue;
    }
    // All corners covered but no single ball: probably inside several balls together.
    if (all_covered && budget > 0 && level < kMaxLevel) {
      SubCell s;
      if constexpr (V) {
        s = children[child];
      } else {
        s.level = level;
        for (int a = 0; a < D; ++a) {
          s.lo[a] = parent.lo[a] + ((child >> a) & 1) * child_step(level);
        }
      }
      append();
      split(w, s, near, near_count, budget - 1, cover);
    } else if (V && D == 2) {
      joining[joins++] = child;
    } else {
      push_child(w, parent, child, cover);
      if constexpr (V) cover.back() = children[child];
    }
  }
  append();
  w.peak_subcells = std::max(w.peak_subcells, w.live_subcells);
}

// Whether two of the balls reaching into `parent` together contain its child: tried only for
// pairs that between them cover all of the child's corners (a necessary condition). Children
// like these lie along the seam where two balls' spheres cross inside the covered region;
// without this test they would be split again and again towards the seam.
// With a map, `bound` is the child with its bound of r.
template <int D, bool V>
inline bool Sampler<D, V>::inside_two_balls(const Worker& w, const SubCell& parent, int child,
                                            [[maybe_unused]] const SubCell& bound,
                                            const Image* near, const std::uint32_t* ball_covers,
                                            std::size_t near_count) {
  const std::uint32_t corners = kChildCorners[child];
  const double half = kLevelSize[parent.level + 1];
  const std::array<double, D>& side = frame_side(w);
  double lo[D], hi[D];
  for (int a = 0; a < D; ++a) {
    lo[a] = (parent.corner(a) + ((child >> a) & 1) * half) * side[a];
    hi[a] = (parent.corner(a) + (((child >> a) & 1) + 1) * half) * side[a];
  }
  for (std::size_t i = 0; i < near_count; ++i) {
    if ((ball_covers[i] & corners) == 0) continue;
    for (std::size_t j = i + 1; j < near_count; ++j) {
      if (((ball_covers[i] | ball_covers[j]) & corners) != corners) continue;
      bool inside;
      if constexpr (V) {
        // Unequal balls: the radii the child's bound gives each (the test holds for any two).
        inside = detail::box_inside_two_balls<D>(lo, hi, near[i].x.data(), near[j].x.data(),
                                                 cover_limit(bound, near[i]),
                                                 cover_limit(bound, near[j]));
      } else {
        inside = detail::box_inside_two_balls<D>(lo, hi, near[i].x.data(), near[j].x.data(),
                                                 cover_limit2_);
      }
      if (inside) return true;
    }
  }
  return false;
}

// Room in a tail for `more` sub-cells: at least twice its capacity, as push_back's doubling
// gives, or what they need, so that a split's children take one allocation at most and the
// capacity never exceeds what pushing them one by one would reach.
template <int D, bool V>
inline void Sampler<D, V>::reserve_tail(std::vector<SubCell>& tail, std::size_t more) {
  if (tail.size() + more > tail.capacity()) {
    tail.reserve(std::max(2 * tail.capacity(), tail.size() + more));
  }
}

template <int D, bool V>
inline void Sampler<D, V>::push_child(Worker& w, const SubCell& parent, int child,
                                      std::vector<SubCell>& cover) {
  SubCell s;
  s.level = parent.level + 1;
  for (int a = 0; a < D; ++a) {
    s.lo[a] = parent.lo[a] + ((child >> a) & 1) * child_step(s.level);
  }
  cover.push_back(s);
  ++w.live_subcells;
}

}  // namespace
}  // namespace pdsgen
