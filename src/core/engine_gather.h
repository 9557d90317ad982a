// Internal to the engine: the kept points a visit sees, as images in its frame, and the tests of a
// dart or a sub-cell against their balls. Member functions of Sampler, included at the end of
// sampler_engine.h, which declares them.
#pragma once

#include "sampler_engine.h"

namespace pdsgen {
namespace {

// Collects the kept points of cell m and its neighbours as images in m's frame; the
// neighbours' kept after time `seen` also go to w.fresh_images, `fresh` of them (m's own were
// applied to its cover when it kept them). Without a map; with one, gather_part().
template <int D, bool V>
template <bool kFilter>
inline std::size_t Sampler<D, V>::gather(Worker& w, std::int64_t m, const Index& im, double seen,
                                         std::size_t& fresh) const {
  static_assert(!V, "with a map, gather_part()");
  std::size_t count = 0;
  fresh = 0;
  std::array<double, D> origin;
  for (int a = 0; a < D; ++a) origin[a] = static_cast<double>(im[a]) * side_[a];
  // Locals, so that the stores to the images do not make the loop reload them.
  Image* const images = w.images.data();
  Image* const fresh_images = w.fresh_images.data();
  PointBlock<D, V>* const* const blocks = points_.chunks();
  const auto add = [&](std::int64_t j, const std::array<double, D>& shift) {
    for (std::uint32_t point = head_[j]; point != kNoPoint;) {
      const PointBlock<D, V>& b = *blocks[point >> kPointBlockBits];
      const std::size_t k = offset(point);
      double x[D];
      for (int a = 0; a < D; ++a) x[a] = b.x[k * D + a] + shift[a] - origin[a];
      Image& image = images[count++];
      for (int a = 0; a < D; ++a) image.x[a] = x[a];
      image.point = point;
      if constexpr (kFilter) {
        // Without a branch (as in gather_part): the buffers hold the whole neighbourhood.
        // Written from the values, not copied from `image`: reading back the stores just
        // made stalls (the copy's wide loads span two of them, which cannot be forwarded).
        Image& copy = fresh_images[fresh];
        for (int a = 0; a < D; ++a) copy.x[a] = x[a];
        copy.point = point;
        fresh += (j != m) & (b.time[k] > seen);
      }
      point = b.next[k];
    }
  };
  add(m, std::array<double, D>{});
  grid_.for_each_neighbour(m, im, add);
  return count;
}

// With a map: collects, as images in the frame of the part being visited (w.part, of cell m),
// the kept points that some point of the part can conflict with: nearer to the part than
// reach(r_hi, r(y)), r_hi the largest r over the part, with a relative margin of 1e-9 for the
// rounding of the returned coordinates and of r. Those kept after `seen` by other parts (of m
// or of its neighbours) also go to w.fresh_images, `fresh` of them; the part's own were
// applied to its cover when it kept them.
//
// Only the parts of m and of its neighbours whose boxes reach within reach(r_hi, r_max) of the
// part are walked, r_max the largest r of the neighbour's points (cell_rmax_): a point lies in
// the box of the part that kept it, to the rounding of its coordinates, which the margin
// covers; the test per point then decides as it would over every point. Of a part that keeps
// its points by octant only the octants within reach are walked, likewise (SAMPLER.md,
// "Parts"). kCut: some cell is cut into parts (else each cell is its one part,
// first_part_[c] == c, and the walk is plain).
template <int D, bool V>
template <bool kFilter, bool kCut>
inline std::size_t Sampler<D, V>::gather_part(Worker& w, std::int64_t m, const Index& im,
                                              double seen, std::size_t& fresh) const {
  if constexpr (kCut) {
    // A run whose parts keep octants has cells of 8 x 8 x 8 parts too (3D; in 2D kDeep is moot).
    if (octant_part_count_ != 0) {
      return sum_rule_ ? gather_part_by<kFilter, true, true, true, true>(w, m, im, seen, fresh)
                       : gather_part_by<kFilter, true, false, true, true>(w, m, im, seen, fresh);
    }
    if (D == 3 && finest_cut_cells_ != 0) {
      return sum_rule_ ? gather_part_by<kFilter, true, true, false, true>(w, m, im, seen, fresh)
                       : gather_part_by<kFilter, true, false, false, true>(w, m, im, seen, fresh);
    }
  }
  return sum_rule_ ? gather_part_by<kFilter, kCut, true, false, false>(w, m, im, seen, fresh)
                   : gather_part_by<kFilter, kCut, false, false, false>(w, m, im, seen, fresh);
}

// gather_part() for one rule (kSum: `sum`), so that no point tests it; kOctants: some part keeps
// its points by octant (octant_part_count_), else no cell is tested for such parts; kDeep: some
// 3D cell is cut into 8 x 8 x 8 parts (finest_cut_cells_), else no cell is tested for that.
template <int D, bool V>
template <bool kFilter, bool kCut, bool kSum, bool kOctants, bool kDeep>
inline std::size_t Sampler<D, V>::gather_part_by(Worker& w, std::int64_t m, const Index& im,
                                                 double seen, std::size_t& fresh) const {
  const auto reach = [](double a, double b) { return rule_reach<kSum>(a, b); };
  std::size_t count = 0;
  Image* const images = w.images.data();
  Image* const fresh_images = w.fresh_images.data();
  PointBlock<D, V>* const* const blocks = points_.chunks();
  const std::array<double, D> origin = w.origin;
  const std::array<double, D> side = w.side;
  // A local: the stores to the images would make the loop reload the worker's.
  const double r_hi = w.r_hi;
  // Inlined at each of its calls: out of line, its captures cost loads and stores per point.
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
  // x and y side by side: the same sums, gaps and squares, added in the same order.
  const __m128d origin_xy = _mm_loadu_pd(origin.data()), side_xy = _mm_loadu_pd(side.data());
#endif
  // Counted in a local: through the reference, each point's count was stored.
  std::size_t fresh_count = 0;
  const auto walk = [&](std::uint32_t point, const std::array<double, D>& shift, bool own)
      __attribute__((always_inline)) {
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    const __m128d shift_xy = _mm_loadu_pd(shift.data());
#endif
    // The image of `point` (entry k of block b), kept when within reach; moves `point` on to
    // the next of its list and returns whether it was kept. kCopy: false where no point can be
    // fresh, so that no fresh slot is noted (nor the time loaded).
    const auto step = [&](const PointBlock<D, V>& b, std::size_t k, auto copy_tag)
        __attribute__((always_inline)) {
      constexpr bool kCopy = decltype(copy_tag)::value;
      // The image's coordinates, written to its slot below.
      double x[D];
      double gap2 = 0;
      int a = 0;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
      const __m128d x_xy = _mm_sub_pd(_mm_add_pd(_mm_loadu_pd(&b.x[k * D]), shift_xy), origin_xy);
      _mm_storeu_pd(x, x_xy);
      gap2 = box_gap2_xy(x_xy, _mm_setzero_pd(), side_xy);
      a = 2;
#endif
      for (; a < D; ++a) {
        x[a] = b.x[k * D + a] + shift[a] - origin[a];
        const double gap = larger(larger(-x[a], x[a] - side[a]), 0.0);
        gap2 += gap * gap;
      }
      const double ry = b.r[k];
      const std::uint32_t id = point;
      point = b.next[k];
      const double r = reach(r_hi, ry);
      // Written in any case and counted when kept, without a branch: whether a point is
      // within reach is a coin toss the branch predictor loses (the buffers hold every
      // point of the neighbourhood, so the slot after the last kept one exists).
      const bool kept = gap2 < r * r * (1 + 1e-9);
      Image& image = images[count];
      for (int a = 0; a < D; ++a) image.x[a] = x[a];
      image.r = ry;
      image.point = id;
      if constexpr (kFilter && !kOctants && kCopy) {
        // The image's slot, copied from once the walk is done (copied now, the stores just
        // made would stall the loads; see gather()), and counted without a branch: with short
        // lists the loop below mispredicts, 2-5 % more time at Q = 2 and 4.
        fresh_images[fresh_count].point = static_cast<std::uint32_t>(count);
        fresh_count += kept & (b.time[k] > seen);
      }
      count += kept;
      return kept;
    };
    if constexpr (kFilter && kOctants) {
      // A list is newest first, so its points kept after `seen` come first: only those can be
      // fresh (few, so the branch that copies one is one the predictor gets right; at Q = 16,
      // where parts keep points by octant, 4 % fewer instructions).
      while (!own && point != kNoPoint) {
        const PointBlock<D, V>& b = *blocks[point >> kPointBlockBits];
        const std::size_t k = offset(point);
        const bool later = b.time[k] > seen;
        if (step(b, k, std::true_type{}) & later) fresh_images[fresh_count++] = images[count - 1];
        if (!later) break;
      }
    }
    if (kFilter && !kOctants && own) {
      // The visited part's own points are never fresh: no slot to note, no time to load.
      while (point != kNoPoint) {
        step(*blocks[point >> kPointBlockBits], offset(point), std::false_type{});
      }
    } else {
      while (point != kNoPoint) {
        step(*blocks[point >> kPointBlockBits], offset(point), std::true_type{});
      }
    }
  };
  // The parts of cell j (bits) that keep their points by octant (init_octants), placed as
  // `shift` says; lo: the visited part's box in j's frame. As for a cell below, an octant whose
  // box, grown by the margin, lies at least reach(r_hi, r_max) from the visited part, r_max the
  // largest r of its points, holds no point the test keeps. Its box is the half of the part
  // along each axis that point_list() put the point in.
  const auto octant_walk = [&](std::int64_t j, std::uint64_t parts,
                               const std::array<double, D>& shift, const double* lo) {
    const std::uint32_t first = first_part_[j];
    const int level = part_level_[j];
    constexpr int kMostPerAxis = 1 << (D == 2 ? detail::kMaxPartLevel2d : detail::kMaxPartLevel3d);
    // Per axis and part index along it, the squared gaps from the visited box to the lower and
    // upper halves of the parts of that index: once for all of j's parts, not per part (1 %
    // fewer instructions at Q = 16, 3D 1e5).
    double gap2_half[D][kMostPerAxis][2];
    for (int a = 0; a < D; ++a) {
      const double part_side = side_[a] * kLevelSize[level];
      const double hi = lo[a] + side[a];
      for (int i = 0; i < (1 << level); ++i) {
        const double part_lo = static_cast<double>(i) * part_side;
        const double part_mid = part_lo + 0.5 * part_side;
        const double low = larger(larger(part_lo - hi, lo[a] - part_mid) - part_margin_[a], 0.0);
        const double high =
            larger(larger(part_mid - hi, lo[a] - (part_lo + part_side)) - part_margin_[a], 0.0);
        gap2_half[a][i][0] = low * low;
        gap2_half[a][i][1] = high * high;
      }
    }
    for (; parts != 0; parts &= parts - 1) {
      const std::uint32_t q = static_cast<std::uint32_t>(__builtin_ctzll(parts));
      const std::size_t k = octant_index_[first + q];
      const std::uint32_t* heads = &octant_head_[k << D];
      std::uint32_t octants = octant_occupied_[k];
      if (first + q == w.part) {
        for (; octants != 0; octants &= octants - 1) {
          walk(heads[__builtin_ctz(octants)], shift, true);
        }
        continue;
      }
      // Every octant's sum at once, added as the test per occupied octant added them (the same
      // doubles): summed there, indexed by the octant's bits, they cost twice the instructions
      // (1 % at Q = 16, 3D 1e4 and 1e5).
      const double* gap2_axis[D];
      for (int a = 0; a < D; ++a) gap2_axis[a] = gap2_half[a][detail::part_index(q, level, a)];
      double gap2_octant[1 << D];
      for (int o = 0; o < (1 << D); ++o) {
        double gap2 = 0;
        for (int a = 0; a < D; ++a) gap2 += gap2_axis[a][(o >> a) & 1];
        gap2_octant[o] = gap2;
      }
      const float* rmax = &octant_rmax_[k << D];
      for (; octants != 0; octants &= octants - 1) {
        const int o = __builtin_ctz(octants);
        const double gap2 = gap2_octant[o];
        const double reach_o = reach(r_hi, static_cast<double>(rmax[o]));
        if (gap2 > 0 && gap2 >= reach_o * reach_o * (1 + 1e-9)) continue;
        walk(heads[o], shift, false);
      }
    }
  };
  // The part's gaps to the cells around its own (0 when the part is the whole cell).
  double gap2_at[D][3];
  if constexpr (kCut) {
    detail::neighbour_gaps2<D>(w.part_lo.data(), side.data(), side_, part_margin_, gap2_at);
  }
  // Cell j, placed next to m as `box` says (its points moved by `shift`); `self`: j is m.
  const auto cell = [&](std::int64_t j, const std::array<double, D>& shift, const NeighbourBox& box,
                        bool self) __attribute__((always_inline)) {
    if constexpr (!kCut) {
      walk(head_[j], shift, j == m);
      return;
    }
    if constexpr (D == 3 && kDeep) {
      // A cell of 8 x 8 x 8 parts: its occupied parts a word per plane (x-y bits), the parts
      // within reach the range parts_near would give, plane by plane; none keeps octants
      // (detail::part_level). Walked in part order, as the word below is. (The emptiness and
      // reach tests repeat those below: taken once before the branch, they measured 0.8 % more
      // instructions at 3D 1e4, ratio 16, and 0.5 % at 2D 1e5, ratio 4.)
      if (part_level_[j] == 3) {
        // No point yet (a kept point's r is positive).
        const double r_max = static_cast<double>(cell_rmax_[j]);
        if (r_max == 0) return;
        const double rho = reach(r_hi, r_max);
        double gap2 = 0;
        for (int a = 0; a < D; ++a) gap2 += gap2_at[a][box.side[a]];
        if (gap2 > 0 && gap2 >= rho * rho * (1 + 1e-9)) return;
        double lo[D];
        for (int a = 0; a < D; ++a) lo[a] = w.part_lo[a] - box.corner[a];
        int first_at[D], last_at[D];
        if (!detail::part_ranges<D>(3, inverse_side_, lo, side.data(), rho, part_margin_, first_at,
                                    last_at)) {
          return;
        }
        const std::uint64_t row = ((std::uint64_t{2} << (last_at[0] - first_at[0])) - 1)
                                  << first_at[0];
        const std::uint64_t xy =
            row * detail::kSpread[detail::spread_index(3, first_at[1], last_at[1])];
        const std::uint32_t first = first_part_[j];
        for (int z = first_at[2]; z <= last_at[2]; ++z) {
          for (std::uint64_t bits = occupied_[j * kPartWords + z] & xy; bits != 0;
               bits &= bits - 1) {
            const std::uint32_t q = first + 64 * static_cast<std::uint32_t>(z) +
                                    static_cast<std::uint32_t>(__builtin_ctzll(bits));
            walk(head_[q], shift, q == w.part);
          }
        }
        return;
      }
    }
    std::uint64_t parts = occupied_[j * kPartWords];
    if (parts == 0) return;
    // reach(r_hi, r(y)) is at most rho for j's points, so none is kept when j's whole box is
    // out of reach (detail::neighbour_gaps2).
    const double rho = reach(r_hi, static_cast<double>(cell_rmax_[j]));
    double gap2 = 0;
    for (int a = 0; a < D; ++a) gap2 += gap2_at[a][box.side[a]];
    if (gap2 > 0 && gap2 >= rho * rho * (1 + 1e-9)) return;
    const std::uint32_t first = first_part_[j];
    const int level = part_level_[j];
    // The visited part's box in j's frame.
    double lo[D];
    // Cut once, every part of m touches the visited one: parts_near would return them all
    // (skipped in 2D only: in 3D the test measured dearer than the calls it saved).
    if (level > 1 || (level == 1 && !(D == 2 && self))) {
      for (int a = 0; a < D; ++a) lo[a] = w.part_lo[a] - box.corner[a];
      parts &= detail::parts_near<D>(level, inverse_side_, lo, side.data(), rho, part_margin_);
    }
    std::uint64_t by_octant = 0;
    if constexpr (kOctants) {
      by_octant = octant_parts_[j] & parts;
      parts &= ~by_octant;
    }
    for (; parts != 0; parts &= parts - 1) {
      const std::uint32_t q = first + static_cast<std::uint32_t>(__builtin_ctzll(parts));
      walk(head_[q], shift, q == w.part);
    }
    if (kOctants && by_octant != 0) {
      for (int a = 0; a < D; ++a) lo[a] = w.part_lo[a] - box.corner[a];
      octant_walk(j, by_octant, shift, lo);
    }
  };
  cell(m, std::array<double, D>{}, NeighbourBox{}, true);
  grid_.for_each_neighbour_offset(
      m, im,
      [&](std::int64_t j, const std::array<double, D>& shift, std::size_t n)
          __attribute__((always_inline)) { cell(j, shift, neighbour_boxes_[n], false); });
  if constexpr (kFilter && !kOctants) {
    for (std::size_t n = 0; n < fresh_count; ++n) fresh_images[n] = images[fresh_images[n].point];
  }
  fresh = fresh_count;
  return count;
}

// Whether a dart at x (cell frame; with a map, of radius rx) conflicts with a gathered point.
template <int D, bool V>
inline bool Sampler<D, V>::covers_point(const std::array<double, D>& x, double rx,
                                        const Image* images, std::size_t count) const {
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
  // x and y side by side: the same differences and squares, added in the same order.
  const __m128d x_xy = _mm_loadu_pd(x.data());
#endif
  for (std::size_t n = 0; n < count; ++n) {
    double d2 = 0;
    int a = 0;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    __m128d d_xy = _mm_sub_pd(x_xy, _mm_loadu_pd(images[n].x.data()));
    d_xy = _mm_mul_pd(d_xy, d_xy);
    d2 = _mm_cvtsd_f64(d_xy) + _mm_cvtsd_f64(_mm_unpackhi_pd(d_xy, d_xy));
    a = 2;
#endif
    for (; a < D; ++a) {
      const double d = x[a] - images[n].x[a];
      d2 += d * d;
    }
    if constexpr (V) {
      const double r = reach(rx, images[n].r);
      if (d2 < r * r) return true;
    } else if (d2 < radius2_) {
      return true;
    }
  }
  return false;
}

// True when one exclusion ball contains the whole sub-cell (farthest-corner test; with a map
// the ball of radius reach(r_lo, r(y)), which every point of the sub-cell conflicts in).
template <int D, bool V>
inline bool Sampler<D, V>::covers_subcell(const Worker& w, const SubCell& s, const Image* images,
                                          std::size_t count) const {
  const double size = kLevelSize[s.level];
  const std::array<double, D>& side = frame_side(w);
  for (std::size_t n = 0; n < count; ++n) {
    double far2 = 0;
    for (int a = 0; a < D; ++a) {
      const double lo = s.corner(a) * side[a] - images[n].x[a];
      const double hi = (s.corner(a) + size) * side[a] - images[n].x[a];
      far2 += larger(lo * lo, hi * hi);
    }
    if (far2 < cover_limit(s, images[n])) return true;
  }
  return false;
}

// The margin-reduced square of the radius within which a ball contains a sub-cell: R^2, or
// with a map reach(r_lo, r(y))^2 for the sub-cell's (or cell's) bound r_lo. r_lo is at most
// r(x) for every x of the sub-cell, and reach() grows with each argument, so a point x within
// it of y conflicts with y: |x - y| < reach(r(x), r(y)). The relative margin covers the
// rounding of r(x) and of this product.
template <int D, bool V>
template <typename Bounded>
inline double Sampler<D, V>::cover_limit(const Bounded& b, const Image& image) const {
  if constexpr (V) {
    const double r = reach(b.r_lo, image.r);
    return r * r * (1.0 - kCoverMargin);
  } else {
    return cover_limit2_;
  }
}

// Drops from the cover's mask the boxes that one ball contains.
template <int D, bool V>
inline void Sampler<D, V>::clear_ball(const Worker& w, Cover& cover, const Image& image) const {
  if constexpr (V) {
    if (cover.r_lo == kInfinity) return;
    frame_mask(w).clear_within(cover.mask, image.x.data(), cover_limit(cover, image));
  } else {
    mask_.clear_ball(cover.mask, image.x.data());
  }
}

}  // namespace
}  // namespace pdsgen
