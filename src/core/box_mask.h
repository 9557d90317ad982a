// Internal to the core: the first level of a cell's cover, a bit mask of 8 boxes per axis (64
// in 2D, 512 in 3D), and the operations the sampler needs on it: drop the boxes one exclusion
// ball contains, count them, find the k-th one for a dart, and find the boxes whose corners the
// balls all cover.
#pragma once

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>
// SSE2 (every x86-64) takes two comparisons at a time; elsewhere, or with PDSGEN_NO_SIMD (to
// test that path on x86), plain code makes the same decisions.
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
#include <emmintrin.h>
#endif

namespace pdsgen::detail {

// kSelectInByte[b * 8 + r]: the position of bit r among the set bits of byte b (0 past them).
inline constexpr std::array<std::uint8_t, 256 * 8> kSelectInByte = [] {
  std::array<std::uint8_t, 256 * 8> table{};
  for (int b = 0; b < 256; ++b) {
    int rank = 0;
    for (int bit = 0; bit < 8; ++bit) {
      if (b >> bit & 1) {
        table[static_cast<std::size_t>(b * 8 + rank++)] = static_cast<std::uint8_t>(bit);
      }
    }
  }
  return table;
}();

template <int D>
class BoxMask {
 public:
  // Boxes per axis, as a dyadic level of the cell (side 2^-kLevel of the cell's side).
  static constexpr int kLevel = 3;
  static constexpr int kSide = 1 << kLevel;
  // Bit index x + kSide * (y + kSide * z): a row of kSide boxes along x lies in one word.
  static constexpr int kRows = D == 2 ? kSide : kSide * kSide;
  static constexpr int kBoxes = kRows * kSide;
  static constexpr int kWords = (kBoxes + 63) / 64;
  static constexpr std::uint64_t kFullWord =
      kBoxes >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << kBoxes) - 1;
  static_assert(kSide == 8, "clear_ball's search is written for 8 boxes per axis");

  // Boxes of a cell with the given sides, for balls of the given radius; a box is dropped when
  // its farthest corner is nearer than sqrt(limit2) to a ball's centre (the caller's
  // margin-reduced R^2, at least 1e-12 R^2 below it).
  BoxMask(const std::array<double, D>& side, double radius, double limit2)
      : side_(side), limit2_(limit2) {
    for (int a = 0; a < D; ++a) {
      // The same arithmetic as a dyadic sub-cell's corner times the side, so that a box and
      // its children agree on their faces.
      for (int i = 0; i <= kSide; ++i) edge_[a][i] = (i * (1.0 / kSide)) * side_[a];
      edge_[a][kSide + 1] = side_[a];  // padding for far_faces(): its square is never used
    }
    // Without a radius (the variable-density engine, which takes clear_within alone), no table.
    if constexpr (D == 2) {
      if (radius > 0) build_table(radius);
    }
  }

  // The box that holds the point x of the cell's frame.
  std::uint32_t box_of(const double* x) const {
    std::uint32_t index = 0;
    for (int a = D - 1; a >= 0; --a) {
      const double scaled = x[a] / side_[a] * kSide;
      const auto i = static_cast<std::uint32_t>(
          std::min(std::max(scaled, 0.0), static_cast<double>(kSide - 1)));
      index = index * kSide + i;
    }
    return index;
  }

  // Clears from `mask` the boxes that the ball of radius R around x (cell frame) contains: a box
  // is inside when its farther faces' squared distances, summed over the axes, are below the
  // margin-reduced R^2 (its farthest corner is inside). Only rows that can hold such a box are
  // visited, and a row's boxes come from comparing its limit with the eight x distances at once
  // (without SSE2: by counting the sorted distances below it).
  void clear_ball(std::uint64_t* mask, const double* x) const {
    if constexpr (D == 2) {
      mask[0] &= ~table_boxes(x);
    } else {
      clear_within(mask, x, limit2_);
    }
  }

  // The same for a ball of any radius: clears the boxes whose farthest corner is nearer than
  // sqrt(limit2) to x (the caller's margin-reduced square radius). The 2D table holds one radius;
  // this search takes any.
  void clear_within(std::uint64_t* mask, const double* x, double limit2) const {
    // A box can lie inside the ball only if its farther face on every axis is within R; that
    // face is at least a box width away when the centre lies outside the cell's slab along the
    // axis, half a width when inside. Many balls gathered from neighbours fail this at once.
    double reach2 = 0;
    for (int a = 0; a < D; ++a) {
      const double width = edge_[a][1];
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
      // The same values by max and mask instructions: whether a neighbour's centre lies
      // outside the slab is a coin toss the branch predictor loses (std::max(p, q) is
      // maxsd(q, p)).
      const __m128d centre = _mm_set_sd(x[a]), zero = _mm_setzero_pd();
      const __m128d outside = _mm_sub_sd(centre, _mm_set_sd(side_[a]));
      const __m128d gap = _mm_max_sd(zero, _mm_max_sd(outside, _mm_sub_sd(zero, centre)));
      const __m128d beyond = _mm_cmpgt_sd(gap, zero);
      const __m128d far = _mm_or_pd(_mm_and_pd(beyond, _mm_add_sd(gap, _mm_set_sd(width))),
                                    _mm_andnot_pd(beyond, _mm_set_sd(0.5 * width)));
      const double nearest_far = _mm_cvtsd_f64(far);
#else
      const double gap = std::max(std::max(-x[a], x[a] - side_[a]), 0.0);
      const double nearest_far = gap > 0 ? gap + width : 0.5 * width;
#endif
      reach2 += nearest_far * nearest_far;
    }
    if (reach2 >= limit2) return;
    // An empty mask (its boxes went to the tail or were dropped) has nothing left to clear.
    std::uint64_t any = 0;
    for (int w = 0; w < kWords; ++w) any |= mask[w];
    if (any == 0) return;
    // Per axis, each box's squared farther-face distance and the least of them.
    alignas(16) double along[D][kSide];
    double nearest[D];
    for (int a = 0; a < D; ++a) nearest[a] = far_faces(a, x[a], along[a]);
    const double nearest_x = nearest[0];
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    const double* along_x = along[0];
    const __m128d x01 = _mm_load_pd(along_x), x23 = _mm_load_pd(along_x + 2);
    const __m128d x45 = _mm_load_pd(along_x + 4), x67 = _mm_load_pd(along_x + 6);
    // The boxes of a row whose distance is below the limit, two comparisons at a time.
    const auto row_boxes = [&](double row_limit) {
      const __m128d t = _mm_set1_pd(row_limit);
      const int bits =
          _mm_movemask_pd(_mm_cmplt_pd(x01, t)) | _mm_movemask_pd(_mm_cmplt_pd(x23, t)) << 2 |
          _mm_movemask_pd(_mm_cmplt_pd(x45, t)) << 4 | _mm_movemask_pd(_mm_cmplt_pd(x67, t)) << 6;
      return static_cast<std::uint64_t>(bits);
    };
#else
    std::uint64_t row_bits[kSide + 1];  // the m nearest boxes along x, for every m
    double sorted_x[kSide + 1];
    {
      AxisOrder order_x;
      order_axis(0, x[0], order_x);
      row_bits[0] = 0;
      for (int m = 0; m < kSide; ++m) {
        row_bits[m + 1] = row_bits[m] | std::uint64_t{1} << order_x.box[m];
      }
      for (int m = 0; m <= kSide; ++m) sorted_x[m] = order_x.value[m];
    }
    const auto row_boxes = [&](double row_limit) {
      // How many x distances are below the limit: a branch-free binary search over 8 values.
      int m = sorted_x[3] < row_limit ? 4 : 0;
      m += sorted_x[m + 1] < row_limit ? 2 : 0;
      m += sorted_x[m] < row_limit ? 1 : 0;
      m += sorted_x[m] < row_limit ? 1 : 0;
      return row_bits[m];
    };
#endif
    const double limit = limit2 - nearest_x;
    // 2D: one plane, the whole limit; 3D: kSide planes along z. A plane or row is visited when
    // its nearest box can lie inside (a box's test is x < (limit2 - z) - y).
    const int planes = D == 2 ? 1 : kSide;
    // A plane of kSide rows is one word; one already empty has nothing left to clear.
    static_assert(kSide * kSide == 64, "a plane of boxes is one word");
    for (int z = 0; z < planes; ++z) {
      const double z_part = D == 2 ? 0.0 : along[D - 1][z];
      if (!(z_part + nearest[1] < limit)) continue;
      std::uint64_t word = mask[z];
      if (word == 0) continue;
      const double plane = limit2 - z_part;
      for (int y = 0; y < kSide; ++y) {
        if (!(along[1][y] < plane - nearest_x)) continue;
        word &= ~(row_boxes(plane - along[1][y]) << (y * kSide));
      }
      mask[z] = word;
    }
  }

  // Which corners of the mask's boxes (the 9^D lattice of their faces) some ball covers, as one
  // 9-bit word per lattice row along x. Only rows next to a box still set are filled:
  // begin_corners() notes them, add_corners() ORs in one ball, corner_boxes() reads the boxes.
  static constexpr int kLatticePlanes = D == 2 ? 1 : kSide + 1;
  struct Corners {
    std::uint32_t row[kLatticePlanes][kSide + 1];  // [z][y], bit i: lattice point i along x
    std::uint32_t need[kLatticePlanes];            // per lattice plane, bit y: row y is needed
    double lo[D] = {}, hi[D] = {};                 // the needed points' bounding box (mask frame)
    int first[D] = {}, last[D] = {};               // per axis, the needed points' index range
  };
  // Notes the lattice rows that touch a box set in `mask` and clears every row; returns whether
  // any box is set.
  bool begin_corners(const std::uint64_t* mask, Corners& c) const {
    // Per box plane (+ 1), bit y: box row y is not empty. Each byte's bits folded onto its low
    // bit, then the 8 low bits gathered into the top byte.
    const auto rows_of = [](std::uint64_t word) {
      std::uint64_t t = word | word >> 4;
      t |= t >> 2;
      t = (t | t >> 1) & 0x0101010101010101ULL;
      return static_cast<std::uint32_t>((t * 0x0102040810204080ULL) >> 56);
    };
    std::uint32_t any = 0;
    std::uint64_t planes = 0;  // the union of the box planes
    if constexpr (D == 2) {
      any = rows_of(mask[0]);
      c.need[0] = any | any << 1;  // lattice rows y and y + 1
      planes = mask[0];
    } else {
      std::uint32_t rows_set[kSide + 2] = {};
      for (int z = 0; z < kSide; ++z) rows_set[z + 1] = rows_of(mask[z]);
      for (int z = 0; z <= kSide; ++z) {
        const std::uint32_t boxes = rows_set[z] | rows_set[z + 1];  // box planes z - 1 and z
        c.need[z] = boxes | boxes << 1;                             // lattice rows y and y + 1
        any |= boxes;
      }
      for (int z = 0; z < kSide; ++z) planes |= mask[z];
    }
    if (any == 0) return false;
    for (auto& row : c.row) {
      for (std::uint32_t& points : row) points = 0;
    }
    // The boxes' extent per axis: x from the union of all rows, y from that of the planes.
    std::uint32_t xs = 0;
    for (int y = 0; y < kSide; ++y) xs |= static_cast<std::uint32_t>(planes >> (8 * y)) & 0xff;
    std::uint32_t extent[3] = {xs, any, 0};
    if constexpr (D == 3) {
      for (int z = 0; z < kSide; ++z) extent[2] |= std::uint32_t{mask[z] != 0} << z;
    }
    for (int a = 0; a < D; ++a) {
      c.first[a] = __builtin_ctz(extent[a]);
      c.last[a] = 32 - __builtin_clz(extent[a]);
      c.lo[a] = edge_[a][c.first[a]];
      c.hi[a] = edge_[a][c.last[a]];
    }
    return true;
  }
  // Whether the ball around x can cover a needed lattice point: it reaches their bounding box.
  static bool reaches(const Corners& c, const double* x, double limit2) {
    double gap2 = 0;
    for (int a = 0; a < D; ++a) {
      const double gap = std::max(std::max(c.lo[a] - x[a], x[a] - c.hi[a]), 0.0);
      gap2 += gap * gap;
    }
    return gap2 < limit2;
  }
  // ORs in the needed lattice points nearer than sqrt(limit2) to x (in the mask's frame: a
  // cell's, or with a map a part's).
  void add_corners(Corners& c, const double* x, double limit2) const {
    if (!reaches(c, x, limit2)) return;
    // The squared distances to the faces: along x all of them (compared at once), along y and z
    // those of the needed range.
    alignas(16) double dx2[kSide + 2];
    for (int i = 0; i < kSide + 2; ++i) {
      const double d = edge_[0][i] - x[0];
      dx2[i] = d * d;
    }
    double dy2[kSide + 1];
    for (int j = c.first[1]; j <= c.last[1]; ++j) {
      const double d = edge_[1][j] - x[1];
      dy2[j] = d * d;
    }
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    const __m128d x01 = _mm_load_pd(dx2), x23 = _mm_load_pd(dx2 + 2);
    const __m128d x45 = _mm_load_pd(dx2 + 4), x67 = _mm_load_pd(dx2 + 6);
    const __m128d x89 = _mm_load_pd(dx2 + 8);  // lane 9 repeats point 8 (the padding)
#endif
    const int z_first = D == 2 ? 0 : c.first[D - 1], z_last = D == 2 ? 0 : c.last[D - 1];
    for (int z = z_first; z <= z_last; ++z) {
      double plane = limit2;
      if constexpr (D == 3) {
        const double dz = edge_[D - 1][z] - x[D - 1];
        plane = limit2 - dz * dz;
      }
      std::uint32_t rows = c.need[z];
      if (!(plane > 0) || rows == 0) continue;
      for (; rows != 0; rows &= rows - 1) {
        const int y = __builtin_ctz(rows);
        const double rest = plane - dy2[y];
        if (!(rest > 0)) continue;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
        const __m128d t = _mm_set1_pd(rest);
        const int bits =
            _mm_movemask_pd(_mm_cmplt_pd(x01, t)) | _mm_movemask_pd(_mm_cmplt_pd(x23, t)) << 2 |
            _mm_movemask_pd(_mm_cmplt_pd(x45, t)) << 4 |
            _mm_movemask_pd(_mm_cmplt_pd(x67, t)) << 6 | _mm_movemask_pd(_mm_cmplt_pd(x89, t)) << 8;
        c.row[z][y] |= static_cast<std::uint32_t>(bits);
#else
        std::uint32_t bits = 0;
        for (int i = 0; i <= kSide; ++i) bits |= std::uint32_t{dx2[i] < rest} << i;
        c.row[z][y] |= bits;
#endif
      }
    }
  }
  // The boxes set in `mask` whose 2^D corners are all covered, into `out`; returns whether any.
  // Box (i, j, k) has its corners at points i and i + 1 of rows (j | j + 1, k | k + 1) (in 2D
  // of rows j and j + 1). Visits the set boxes one by one: the masks this is asked about hold
  // few.
  static bool corner_boxes(const Corners& c, const std::uint64_t* mask, std::uint64_t* out) {
    std::uint64_t any = 0;
    for (int z = 0; z < kWords; ++z) {
      std::uint64_t word = 0;
      for (std::uint64_t bits = mask[z]; bits != 0; bits &= bits - 1) {
        const int bit = __builtin_ctzll(bits);
        const int x = bit % kSide, y = bit / kSide;
        std::uint32_t all = c.row[z][y] & c.row[z][y + 1];
        if constexpr (D == 3) all &= c.row[z + 1][y] & c.row[z + 1][y + 1];
        word |= static_cast<std::uint64_t>((all >> x & 3) == 3) << bit;
      }
      out[z] = word;
      any |= word;
    }
    return any != 0;
  }

  // Set bits of a word. Written out because the builtin calls libgcc without -mpopcnt.
  static int popcount(std::uint64_t x) {
    x = x - ((x >> 1) & 0x5555555555555555ULL);
    x = (x & 0x3333333333333333ULL) + ((x >> 2) & 0x3333333333333333ULL);
    x = (x + (x >> 4)) & 0x0f0f0f0f0f0f0f0fULL;
    return static_cast<int>((x * 0x0101010101010101ULL) >> 56);
  }

  // The boxes set in the whole mask. 3D with SSE2: the same byte counts as popcount(), two
  // words to a register, summed by psadbw.
  static int count(const std::uint64_t* mask) {
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    if constexpr (kWords % 2 == 0) {
      const __m128i m1 = _mm_set1_epi8(0x55), m2 = _mm_set1_epi8(0x33), m4 = _mm_set1_epi8(0x0f);
      __m128i total = _mm_setzero_si128();
      for (int w = 0; w < kWords; w += 2) {
        __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(mask + w));
        x = _mm_sub_epi64(x, _mm_and_si128(_mm_srli_epi64(x, 1), m1));
        x = _mm_add_epi64(_mm_and_si128(x, m2), _mm_and_si128(_mm_srli_epi64(x, 2), m2));
        x = _mm_and_si128(_mm_add_epi64(x, _mm_srli_epi64(x, 4)), m4);
        total = _mm_add_epi64(total, _mm_sad_epu8(x, _mm_setzero_si128()));
      }
      return _mm_cvtsi128_si32(_mm_add_epi64(total, _mm_unpackhi_epi64(total, total)));
    }
#endif
    int set = 0;
    for (int w = 0; w < kWords; ++w) set += popcount(mask[w]);
    return set;
  }

  // The index of the k-th set bit of the mask (k below its count of set bits): its word by
  // counts, then the bit within the word (select_in_word()).
  static std::uint32_t select_bit(const std::uint64_t* mask, std::uint64_t k) {
    assert(k < static_cast<std::uint64_t>(count(mask)));
    if constexpr (kWords == 1) return static_cast<std::uint32_t>(select_in_word(mask[0], k));
    int w = 0;
    for (;; ++w) {
      const std::uint64_t n = static_cast<std::uint64_t>(popcount(mask[w]));
      if (k < n) break;
      k -= n;
    }
    return static_cast<std::uint32_t>(w * 64 + select_in_word(mask[w], k));
  }

  // The index of the k-th set bit of x (k below its count), without a branch: broadword select
  // (Vigna, "Broadword implementation of rank/select queries", 2008). The bytes' running counts
  // side by side in one word; the bytes whose count is at most k, found by one subtraction (no
  // borrow crosses a byte: counts are at most 64, below the byte's high bit), give the byte that
  // holds the bit; a table gives the bit within that byte. A search by halves took a branch per
  // step, each a coin toss on a dart's random rank.
  static int select_in_word(std::uint64_t x, std::uint64_t k) {
    constexpr std::uint64_t kOnes = 0x0101010101010101ULL, kHigh = 0x8080808080808080ULL;
    std::uint64_t s = x - ((x >> 1) & 0x5555555555555555ULL);
    s = (s & 0x3333333333333333ULL) + ((s >> 2) & 0x3333333333333333ULL);
    // Byte i: the bits set in bytes 0 .. i.
    const std::uint64_t running = ((s + (s >> 4)) & 0x0f0f0f0f0f0f0f0fULL) * kOnes;
    const std::uint64_t at_most_k = ((k * kOnes | kHigh) - running) & kHigh;
    const int place = static_cast<int>(((at_most_k >> 7) * kOnes) >> 56) * 8;
    const std::uint64_t before = ((running << 8) >> place) & 0xff;
    return place + kSelectInByte[((x >> place) & 0xff) * 8 + (k - before)];
  }

 private:
  // 2D: the boxes that a ball contains come from a table over the ball centre's position
  // relative to the cell's centre, folded into one quadrant by symmetry (mirroring the mask
  // gives the other three). An entry holds the boxes that the ball contains for every centre in
  // its bin, so it clears a few boxes fewer than the centre's own test near the ball's edge,
  // never more. Bins of R/64 on each axis: at most 129^2 entries, built once per run. The bins
  // hold a few hundred distinct masks, so an entry is a 16-bit index into a palette of them,
  // and a row of bins ends at its last that holds boxes: a fraction of a plain table of masks,
  // which on small runs is a sizeable part of the peak, for one more load per ball.
  static constexpr int kBinsPerRadius = 64;
  using PaletteIndex = std::uint16_t;

  void build_table(double radius) {
    bin_width_ = radius / kBinsPerRadius;
    for (int a = 0; a < D; ++a) {
      centre_[a] = 0.5 * side_[a];
      // A centre farther than side/2 + R from the cell's centre along an axis contains no box.
      bins_[a] = static_cast<int>(std::ceil((centre_[a] + radius) / bin_width_));
    }
    const std::size_t entries = static_cast<std::size_t>(bins_[0]) * bins_[1];
    // The grid's cells are narrower than 2R (at most 129^2 entries): every index fits.
    assert(entries <= std::size_t{std::numeric_limits<PaletteIndex>::max()} + 1);
    // Per axis, bin and box: over every centre of the bin and every point of the box, the
    // largest squared distance along the axis (kSide values per bin).
    std::vector<double> far[D];
    for (int a = 0; a < D; ++a) {
      far[a].resize(static_cast<std::size_t>(bins_[a]) * kSide);
      for (int b = 0; b < bins_[a]; ++b) {
        const double lo = centre_[a] + b * bin_width_;
        const double hi = lo + bin_width_;
        for (int i = 0; i < kSide; ++i) {
          const double d = std::max(edge_[a][i + 1] - lo, hi - edge_[a][i]);
          far[a][static_cast<std::size_t>(b) * kSide + i] = d * d;
        }
      }
    }
    // Each row's entries up to its last that holds boxes (beyond, the ball contains none):
    // the rows far from the cell hold few.
    std::vector<PaletteIndex> index(entries);
    std::size_t kept = 0;
    rows_.resize(static_cast<std::size_t>(bins_[1]));
    Palette palette;
    const PaletteIndex none = palette.index_of(0);
    for (int by = 0; by < bins_[1]; ++by) {
      const double* far_y = &far[1][static_cast<std::size_t>(by) * kSide];
      // Neighbouring bins of a row mostly hold the same mask: only a change is looked up.
      std::uint64_t last = 0;
      PaletteIndex last_index = none;
      int length = 0;
      for (int bx = 0; bx < bins_[0]; ++bx) {
        const std::uint64_t inside =
            bin_boxes(&far[0][static_cast<std::size_t>(bx) * kSide], far_y, limit2_);
        if (inside != last) {
          last = inside;
          last_index = palette.index_of(inside);
        }
        index[kept + static_cast<std::size_t>(bx)] = last_index;
        if (inside != 0) length = bx + 1;
      }
      rows_[static_cast<std::size_t>(by)] = {static_cast<double>(length),
                                             static_cast<std::uint32_t>(kept)};
      kept += static_cast<std::size_t>(length);
    }
    index_.assign(index.begin(), index.begin() + static_cast<std::ptrdiff_t>(kept));
    palette_.clear();
    palette_.reserve(2 * palette.masks().size());
    for (const std::uint64_t boxes : palette.masks()) {
      palette_.push_back(boxes);
      palette_.push_back(mirror_rows(boxes));
    }
  }

  // The boxes (i, j) with far_x[i] + far_y[j] below the limit: those inside every ball centred
  // in the bin whose farther-face distances these are.
  static std::uint64_t bin_boxes(const double* far_x, const double* far_y, double limit2) {
    std::uint64_t inside = 0;
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    // The same sums and comparisons, two boxes at a time.
    const __m128d x01 = _mm_loadu_pd(far_x), x23 = _mm_loadu_pd(far_x + 2);
    const __m128d x45 = _mm_loadu_pd(far_x + 4), x67 = _mm_loadu_pd(far_x + 6);
    const __m128d limit = _mm_set1_pd(limit2);
    for (int j = 0; j < kSide; ++j) {
      const __m128d y = _mm_set1_pd(far_y[j]);
      const int bits = _mm_movemask_pd(_mm_cmplt_pd(_mm_add_pd(x01, y), limit)) |
                       _mm_movemask_pd(_mm_cmplt_pd(_mm_add_pd(x23, y), limit)) << 2 |
                       _mm_movemask_pd(_mm_cmplt_pd(_mm_add_pd(x45, y), limit)) << 4 |
                       _mm_movemask_pd(_mm_cmplt_pd(_mm_add_pd(x67, y), limit)) << 6;
      inside |= static_cast<std::uint64_t>(bits) << (j * kSide);
    }
#else
    for (int j = 0; j < kSide; ++j) {
      for (int i = 0; i < kSide; ++i) {
        inside |= std::uint64_t{far_x[i] + far_y[j] < limit2} << (j * kSide + i);
      }
    }
#endif
    return inside;
  }

  // The distinct masks of the table in the order first met, and a hash of them for the build
  // (open addressing, at most half full).
  class Palette {
   public:
    PaletteIndex index_of(std::uint64_t mask) {
      if (2 * (masks_.size() + 1) > slots_.size()) grow();
      std::size_t k = slot_of(mask);
      for (; slots_[k] != 0; k = (k + 1) & (slots_.size() - 1)) {
        if (masks_[slots_[k] - 1] == mask) return static_cast<PaletteIndex>(slots_[k] - 1);
      }
      masks_.push_back(mask);
      slots_[k] = static_cast<std::uint32_t>(masks_.size());
      return static_cast<PaletteIndex>(masks_.size() - 1);
    }
    // The masks, in a buffer of their exact size.
    std::vector<std::uint64_t> masks() const { return {masks_.begin(), masks_.end()}; }

   private:
    std::size_t slot_of(std::uint64_t mask) const {
      return static_cast<std::size_t>((mask * 0x9e3779b97f4a7c15ULL) >> 32) & (slots_.size() - 1);
    }
    void grow() {
      slots_.assign(slots_.empty() ? 1024 : 2 * slots_.size(), 0);
      for (std::size_t n = 0; n < masks_.size(); ++n) {
        std::size_t k = slot_of(masks_[n]);
        while (slots_[k] != 0) k = (k + 1) & (slots_.size() - 1);
        slots_[k] = static_cast<std::uint32_t>(n + 1);
      }
    }
    std::vector<std::uint64_t> masks_;
    std::vector<std::uint32_t> slots_;  // 1 + the mask's index, 0 when empty
  };

  // The table's boxes for a ball around x. A centre that rounding puts in a neighbouring bin is
  // within 1e-15 R of it, far inside the margin of limit2.
  std::uint64_t table_boxes(const double* x) const {
    const double dx = x[0] - centre_[0];
    const double dy = x[1] - centre_[1];
    const double bx = std::fabs(dx) / bin_width_;
    const double by = std::fabs(dy) / bin_width_;
    if (!(by < bins_[1])) return 0;
    const Row& row = rows_[static_cast<std::size_t>(by)];
    if (!(bx < row.length)) return 0;
    // The palette holds each mask and its mirror along x side by side: the side of the cell's
    // centre a ball lies on is a coin toss the predictor loses, so it picks the entry, and the
    // reflection along y is chosen by masks, without a branch either.
    const std::size_t entry = index_[row.start + static_cast<std::size_t>(bx)];
    const std::uint64_t boxes = palette_[2 * entry + static_cast<std::size_t>(dx < 0)];
    const std::uint64_t below = 0 - static_cast<std::uint64_t>(dy < 0);
    // (Rows, bytes, in reverse order.)
    return (__builtin_bswap64(boxes) & below) | (boxes & ~below);
  }

  // Reverses the 8 bits of every byte: box i of each row becomes box 7 - i.
  static std::uint64_t mirror_rows(std::uint64_t x) {
    x = ((x >> 1) & 0x5555555555555555ULL) | ((x & 0x5555555555555555ULL) << 1);
    x = ((x >> 2) & 0x3333333333333333ULL) | ((x & 0x3333333333333333ULL) << 2);
    return ((x >> 4) & 0x0f0f0f0f0f0f0f0fULL) | ((x & 0x0f0f0f0f0f0f0f0fULL) << 4);
  }

  // The squared distance from x to the farther face of box i along axis a.
  double far_face2(int a, int i, double x) const {
    const double lo = edge_[a][i] - x;
    const double hi = edge_[a][i + 1] - x;
    return std::max(lo * lo, hi * hi);
  }

  // far_face2() of every box along axis a (into far, 16-byte aligned); returns the least.
  double far_faces(int a, double x, double* far) const {
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    // Each face's square once, then the larger of each box's two, two boxes at a time.
    alignas(16) double square[kSide + 2];
    const __m128d centre = _mm_set1_pd(x);
    for (int i = 0; i < kSide + 2; i += 2) {
      const __m128d d = _mm_sub_pd(_mm_load_pd(&edge_[a][i]), centre);
      _mm_store_pd(square + i, _mm_mul_pd(d, d));
    }
    __m128d least = _mm_set1_pd(std::numeric_limits<double>::infinity());
    for (int i = 0; i < kSide; i += 2) {
      const __m128d f = _mm_max_pd(_mm_load_pd(square + i), _mm_loadu_pd(square + i + 1));
      _mm_store_pd(far + i, f);
      least = _mm_min_pd(least, f);
    }
    return std::min(_mm_cvtsd_f64(least), _mm_cvtsd_f64(_mm_unpackhi_pd(least, least)));
#else
    double least = std::numeric_limits<double>::infinity();
    for (int i = 0; i < kSide; ++i) {
      far[i] = far_face2(a, i, x);
      least = std::min(least, far[i]);
    }
    return least;
#endif
  }

  // Without SSE2, along x for one ball: each box's squared distance from the ball's centre to
  // its farther face, in ascending order (value), which box that is (box), and a sentinel +inf.
  struct AxisOrder {
    double value[kSide + 1];
    int box[kSide];
  };

  // The squared farther-face distance is V-shaped along the axis (it falls towards the box
  // nearest the centre and rises beyond), so the order is a merge outwards from that box.
  void order_axis(int a, double x, AxisOrder& order) const {
    double far[kSide];
    int nearest = 0;
    for (int i = 0; i < kSide; ++i) {
      far[i] = far_face2(a, i, x);
      nearest = far[i] < far[nearest] ? i : nearest;
    }
    int left = nearest - 1, right = nearest + 1;
    order.value[0] = far[nearest];
    order.box[0] = nearest;
    for (int n = 1; n < kSide; ++n) {
      const bool take_left = right >= kSide || (left >= 0 && far[left] <= far[right]);
      const int i = take_left ? left-- : right++;
      order.value[n] = far[i];
      order.box[n] = i;
    }
    order.value[kSide] = std::numeric_limits<double>::infinity();
  }

  std::array<double, D> side_;
  double limit2_;
  alignas(16) double edge_[D][kSide + 2] = {};  // the boxes' faces per axis (and a padding)
  // The 2D table (build_table): bin width, the cell's centre, bins per axis, the rows (how many
  // entries, where they start), their entries (palette indices) and the palette.
  double bin_width_ = 0;
  double centre_[D] = {};
  int bins_[D] = {};
  struct Row {
    double length;
    std::uint32_t start;
  };
  std::vector<Row> rows_;
  std::vector<PaletteIndex> index_;
  std::vector<std::uint64_t> palette_;  // per distinct mask: it, then its mirror along x
};

}  // namespace pdsgen::detail
