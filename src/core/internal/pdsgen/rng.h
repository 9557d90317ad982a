// pdsgen's own random number generator and conversions. <random> distributions differ between
// standard libraries, so the sampler uses only these: the same seed gives the same numbers on
// every platform with IEEE doubles.
//
// This work is based on: Blackman & Vigna, "Scrambled linear pseudorandom number generators"
// (2018): xoshiro256++ seeded through SplitMix64, as the authors recommend; Steele, Lea &
// Flood, "Fast splittable pseudorandom number generators" (2014) for SplitMix64.
#pragma once

#include <cstdint>

namespace pdsgen {

// The conversions every generator here offers; Bits supplies next(), 64 random bits.
template <typename Bits>
class RandomConversions {
 public:
  // Uniform on [0, 1): the top 53 bits as a multiple of 2^-53 (exact, no rounding).
  double uniform() { return static_cast<double>(bits() >> 11) * 0x1.0p-53; }

  // Exponential with rate 1, by von Neumann's method (Knuth, TAOCP vol. 2, 3.4.1): it uses only
  // comparisons of random integers, so it needs no libm (whose log1p is dispatched to
  // different code on CPUs with and without FMA) and gives the same bits everywhere. A trial
  // draws u, then further numbers while they keep decreasing; an odd run accepts k + u, an even
  // run adds 1 to k and tries again. The result is exact up to the 2^-53 grid of u; about 4.3
  // numbers per call on average.
  double exponential() {
    std::uint64_t whole = 0;
    for (;;) {
      const std::uint64_t first = bits() >> 11;
      std::uint64_t previous = first;
      bool odd = true;
      for (;;) {
        const std::uint64_t candidate = bits() >> 11;
        if (candidate >= previous) break;
        previous = candidate;
        odd = !odd;
      }
      if (odd) return static_cast<double>(whole) + static_cast<double>(first) * 0x1.0p-53;
      ++whole;
    }
  }

  // Uniform integer in [0, n) for n >= 1 (Lemire's multiply-shift with rejection: unbiased).
  std::uint64_t below(std::uint64_t n) {
    __extension__ using Wide = unsigned __int128;  // GCC and Clang; __extension__ for -pedantic
    Wide m = static_cast<Wide>(bits()) * n;
    std::uint64_t low = static_cast<std::uint64_t>(m);
    if (low < n) {
      const std::uint64_t threshold = (0 - n) % n;
      while (low < threshold) {
        m = static_cast<Wide>(bits()) * n;
        low = static_cast<std::uint64_t>(m);
      }
    }
    return static_cast<std::uint64_t>(m >> 64);
  }

 private:
  std::uint64_t bits() { return static_cast<Bits*>(this)->next(); }
};

// The finaliser of SplitMix64 (Stafford's "Mix13"): a bijection of 64-bit words whose output
// bits each depend on every input bit. Used to build keys for counter-based streams.
inline std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// SplitMix64 (Steele, Lea & Flood 2014). Expands a seed into xoshiro's state, and serves as the
// short stream of one sampler event, seeded by a key (see derive_seed and the sampler).
class SplitMix64 : public RandomConversions<SplitMix64> {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() { return mix64(state_ += 0x9e3779b97f4a7c15ULL); }

 private:
  std::uint64_t state_;
};

// Derives a well-mixed 64-bit value from a seed and a stream number, for independent sub-streams
// (per output channel, per grid cell, per test case). Not SplitMix64(seed).next() for stream 0.
inline std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) {
  SplitMix64 mix(seed ^ (0xd1b54a32d192ed03ULL * (stream + 1)));
  return mix.next();
}

// xoshiro256++: the long-period generator for whole jobs (baselines, test data, masks).
class Xoshiro256pp : public RandomConversions<Xoshiro256pp> {
 public:
  explicit Xoshiro256pp(std::uint64_t seed) {
    SplitMix64 mix(seed);
    for (std::uint64_t& word : s_) word = mix.next();
  }

  std::uint64_t next() {
    const std::uint64_t result = rotl(s_[0] + s_[3], 23) + s_[0];
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

 private:
  static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  std::uint64_t s_[4];
};

}  // namespace pdsgen
