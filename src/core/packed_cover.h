// Internal to the core: a 3D cell's cover as it is kept between visits, packed into one heap
// block. In 3D most cells hold a cover at once, with a tenth or so of their 512 boxes left, so a
// packed cover takes well under half the memory of the working form (SAMPLER.md, "Memory").
// A visit unpacks it into its worker's working cover and packs it back at the end.
#pragma once

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>

#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
#include <emmintrin.h>
#endif

#include "box_mask.h"
#include "sampler_model.h"

namespace pdsgen::detail {

// Cover: the engine's working cover (a 512-bit `mask`, a `tail` vector of SubCell, `measure`,
// `seen`, `boxes`); SubCell: a dyadic sub-cell (`lo[3]`, `level`, and with a map V its `r_lo`).
template <class Cover, class SubCell, bool V>
class PackedCover {
 public:
  PackedCover() = default;
  PackedCover(const PackedCover&) = delete;
  PackedCover& operator=(const PackedCover&) = delete;
  ~PackedCover() { delete[] blob_; }

  // The cover's `seen`, rounded down to a float: a lower bound is all a prune needs (SAMPLER.md,
  // "Order independence").
  double seen() const {
    const auto bits = static_cast<std::uint32_t>(blob_[0]);
    float seen;
    std::memcpy(&seen, &bits, sizeof seen);
    return static_cast<double>(seen);
  }

  // Packs `cover`, in place when its size in words is unchanged.
  void pack(const Cover& cover) {
    const std::uint32_t flags = nonzero_quarters(cover.mask);
    const auto quarters = static_cast<std::size_t>(Mask::popcount(flags));
    std::size_t tail = 0;  // the tail's packed bytes
    for (const SubCell& s : cover.tail) tail += subcell_bytes(s.level);
    assert(tail <= 0xffffffffu && cover.boxes <= static_cast<std::uint32_t>(Mask::kBoxes));
    const std::size_t words = packed_words(quarters, tail);
    if (!blob_ || packed_words(blob_) != words) {
      delete[] blob_;
      blob_ = nullptr;  // nothing dangles if new throws
      blob_ = new std::uint64_t[words];
    }
    blob_[words - 1] = 0;  // the padding: no byte of the block is left undefined
    blob_[0] = seen_bits(cover.seen) | std::uint64_t{flags} << 32;
    auto* bytes = reinterpret_cast<unsigned char*>(blob_) + 8;
    const std::uint32_t counts =
        cover.boxes | std::min<std::uint32_t>(static_cast<std::uint32_t>(tail), kLongTail) << 10;
    std::memcpy(bytes, &counts, sizeof counts);
    bytes += sizeof counts;
    // The quarters that are not empty, in order: a pass per quarter kept, not per quarter.
    for (std::uint32_t f = flags; f != 0; f &= f - 1) {
      const int bit = __builtin_ctz(f);
      const std::uint16_t part = quarter_of(cover.mask, bit);
      std::memcpy(bytes, &part, sizeof part);
      bytes += sizeof part;
    }
    if (tail >= kLongTail) {
      const auto length = static_cast<std::uint32_t>(tail);
      std::memcpy(bytes, &length, sizeof length);
      bytes += sizeof length;
    }
    for (const SubCell& s : cover.tail) bytes = put_subcell(bytes, s);
  }

  // Gives the block back (the cell is done).
  void release() {
    delete[] blob_;
    blob_ = nullptr;
  }

  // Unpacks into `cover` (all but a map's bound of r, which is the cell's): the measure by the
  // sums the engine's update_measure() takes, in the same order, so every draw sees the same
  // bits: `box_measure` per box, then `level_measure[level]` per sub-cell of the tail.
  void unpack(Cover& cover, double box_measure, const double* level_measure) const {
    cover.seen = seen();
    const std::uint32_t flags = static_cast<std::uint32_t>(blob_[0] >> 32);
    const auto* bytes = reinterpret_cast<const unsigned char*>(blob_) + kHeadBytes;
    for (std::uint64_t& word : cover.mask) word = 0;
    for (std::uint32_t f = flags; f != 0; f &= f - 1) {
      const int bit = __builtin_ctz(f);
      std::uint16_t part;
      std::memcpy(&part, bytes, sizeof part);
      bytes += sizeof part;
      cover.mask[bit / 4] |= static_cast<std::uint64_t>(part) << (16 * (bit % 4));
    }
    const auto quarters = static_cast<std::size_t>(Mask::popcount(flags));
    const std::size_t tail = packed_tail(blob_, quarters);
    if (tail >= kLongTail) bytes += sizeof(std::uint32_t);
    const std::uint32_t boxes = packed_counts(blob_) & 0x3ff;
    double measure = static_cast<int>(boxes) * box_measure;
    cover.tail.clear();
    for (const unsigned char* const end = bytes + tail; bytes != end;) {
      SubCell& s = cover.tail.emplace_back();
      bytes = get_subcell(bytes, s);
      measure += level_measure[s.level];
    }
    cover.boxes = boxes;
    cover.measure = measure;
    assert(static_cast<std::uint32_t>(Mask::count(cover.mask)) == boxes);
  }

 private:
  using Mask = BoxMask<3>;
  static constexpr int kMaskWords = Mask::kWords;
  // The packed form. Word 0: bits 0-31 `seen` as a float, bit 32 + 4 k + q set when quarter q
  // of mask word k (two rows of 8 boxes) is not empty. Bytes 8-11: the box count (10 bits) and
  // the tail's length in bytes (22 bits; all ones: the length is a 32-bit word after the
  // quarters). Then the quarters that are not empty, 2 bytes each, and the tail's sub-cells in
  // order (put_subcell).
  static constexpr std::uint32_t kLongTail = (std::uint32_t{1} << 22) - 1;
  static constexpr std::size_t kHeadBytes = 12;

  // A packed sub-cell: its level in a byte, its corner, and with a map its bound. A corner at
  // level l is a multiple of the level's side, 2^(kMaxLevel - l) fixed-point units, so each
  // coordinate keeps only its top l bits: in one byte up to level 8 (where nearly every sub-cell
  // is: 4 bytes instead of 13), two up to 16, else all four.
  static_assert(kMaxLevel == 32, "a corner coordinate is 32 bits of fixed point");
  static std::size_t coordinate_bytes(std::uint32_t level) {
    return 1 + (level > 8) + 2 * static_cast<std::size_t>(level > 16);
  }
  static std::size_t subcell_bytes(std::uint32_t level) {
    return 1 + 3 * coordinate_bytes(level) + (V ? sizeof(double) : 0);
  }
  static unsigned char* put_subcell(unsigned char* bytes, const SubCell& s) {
    const std::uint32_t level = s.level;
    assert(level > 0 && level <= static_cast<std::uint32_t>(kMaxLevel));
    const std::uint32_t shift = static_cast<std::uint32_t>(kMaxLevel) - level;
    assert(level == 32 || ((s.lo[0] | s.lo[1] | s.lo[2]) & ((std::uint32_t{1} << shift) - 1)) == 0);
    if (level <= 8) {
      // The level and the three top bytes, in one 4-byte store (little-endian order).
      const std::uint32_t record =
          level | (s.lo[0] >> shift) << 8 | (s.lo[1] >> shift) << 16 | (s.lo[2] >> shift) << 24;
      put_le32(bytes, record);
      bytes += 4;
    } else if (level <= 16) {
      *bytes++ = static_cast<unsigned char>(level);
      for (const std::uint32_t c : s.lo) {
        const auto top = static_cast<std::uint16_t>(c >> shift);
        bytes[0] = static_cast<unsigned char>(top);
        bytes[1] = static_cast<unsigned char>(top >> 8);
        bytes += 2;
      }
    } else {
      *bytes++ = static_cast<unsigned char>(level);
      std::memcpy(bytes, s.lo.data(), 3 * sizeof(std::uint32_t));
      bytes += 3 * sizeof(std::uint32_t);
    }
    if constexpr (V) {
      std::memcpy(bytes, &s.r_lo, sizeof s.r_lo);
      bytes += sizeof s.r_lo;
    }
    return bytes;
  }
  static const unsigned char* get_subcell(const unsigned char* bytes, SubCell& s) {
    const std::uint32_t level = bytes[0];
    const std::uint32_t shift = static_cast<std::uint32_t>(kMaxLevel) - level;
    s.level = level;
    if (level <= 8) {
      const std::uint32_t record = get_le32(bytes);
      for (int a = 0; a < 3; ++a) s.lo[a] = (record >> (8 * a + 8) & 0xff) << shift;
      bytes += 4;
    } else if (level <= 16) {
      ++bytes;
      for (std::uint32_t& c : s.lo) {
        c = (std::uint32_t{bytes[0]} | std::uint32_t{bytes[1]} << 8) << shift;
        bytes += 2;
      }
    } else {
      std::memcpy(s.lo.data(), bytes + 1, 3 * sizeof(std::uint32_t));
      bytes += 1 + 3 * sizeof(std::uint32_t);
    }
    if constexpr (V) {
      std::memcpy(&s.r_lo, bytes, sizeof s.r_lo);
      bytes += sizeof s.r_lo;
    }
    return bytes;
  }
  // Four bytes, least significant first, whatever the machine's order (one move on x86).
  static void put_le32(unsigned char* bytes, std::uint32_t v) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    std::memcpy(bytes, &v, sizeof v);
#else
    for (int k = 0; k < 4; ++k) bytes[k] = static_cast<unsigned char>(v >> (8 * k));
#endif
  }
  static std::uint32_t get_le32(const unsigned char* bytes) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    std::uint32_t v;
    std::memcpy(&v, bytes, sizeof v);
    return v;
#else
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= std::uint32_t{bytes[k]} << (8 * k);
    return v;
#endif
  }

  // Bit 4 k + q set when quarter q of mask word k is not empty.
  static std::uint32_t nonzero_quarters(const std::uint64_t* mask) {
    static_assert(kMaskWords * 4 == 32, "a quarter flag per 16 bits of the mask");
#if defined(__SSE2__) && !defined(PDSGEN_NO_SIMD)
    // x86 is little-endian: 16-bit lane 4 k + q of the mask is quarter q of word k. The lanes'
    // equality to zero, narrowed to bytes, then one bit per byte.
    const __m128i zero = _mm_setzero_si128();
    const auto empty = [&](int k) {
      return _mm_cmpeq_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(mask + k)), zero);
    };
    const auto low =
        static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_packs_epi16(empty(0), empty(2))));
    const auto high =
        static_cast<std::uint32_t>(_mm_movemask_epi8(_mm_packs_epi16(empty(4), empty(6))));
    return ~(low | high << 16);
#else
    std::uint32_t flags = 0;
    for (int k = 0; k < kMaskWords; ++k) {
      for (int q = 0; q < 4; ++q) {
        flags |= std::uint32_t{static_cast<std::uint16_t>(mask[k] >> (16 * q)) != 0} << (4 * k + q);
      }
    }
    return flags;
#endif
  }

  // Quarter `bit` % 4 of mask word `bit` / 4; on a little-endian machine the mask's 16-bit unit
  // `bit`, read in one load.
  static std::uint16_t quarter_of(const std::uint64_t* mask, int bit) {
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    std::uint16_t part;
    std::memcpy(&part, reinterpret_cast<const unsigned char*>(mask) + 2 * bit, sizeof part);
    return part;
#else
    return static_cast<std::uint16_t>(mask[bit / 4] >> (16 * (bit % 4)));
#endif
  }

  static std::size_t packed_words(std::size_t quarters, std::size_t tail) {
    const std::size_t bytes =
        kHeadBytes + 2 * quarters + (tail < kLongTail ? 0 : sizeof(std::uint32_t)) + tail;
    return (bytes + 7) / 8;
  }
  static std::uint32_t packed_counts(const std::uint64_t* blob) {
    std::uint32_t counts;
    std::memcpy(&counts, reinterpret_cast<const unsigned char*>(blob) + 8, sizeof counts);
    return counts;
  }
  static std::size_t packed_tail(const std::uint64_t* blob, std::size_t quarters) {
    const std::uint32_t length = packed_counts(blob) >> 10;
    if (length < kLongTail) return length;
    std::uint32_t long_length;
    std::memcpy(&long_length,
                reinterpret_cast<const unsigned char*>(blob) + kHeadBytes + 2 * quarters,
                sizeof long_length);
    return long_length;
  }
  static std::size_t packed_words(const std::uint64_t* blob) {
    const auto quarters = static_cast<std::size_t>(Mask::popcount(blob[0] >> 32));
    return packed_words(quarters, packed_tail(blob, quarters));
  }
  // `seen` rounded down to a float (past the float range, its largest value): still a lower
  // bound. Times are positive.
  static std::uint32_t seen_bits(double seen) {
    constexpr float kLargest = std::numeric_limits<float>::max();
    const float f = seen >= static_cast<double>(kLargest) ? kLargest : static_cast<float>(seen);
    std::uint32_t bits;
    std::memcpy(&bits, &f, sizeof bits);
    // Rounded up: the next float towards zero (f is positive, so its bits less one).
    return static_cast<double>(f) > seen ? bits - 1 : bits;
  }

  std::uint64_t* blob_ = nullptr;  // owned
};

}  // namespace pdsgen::detail
