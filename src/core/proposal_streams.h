// Internal to the core: the random numbers of the sampler. Every proposal of a cell draws from
// its own short stream, keyed by the seed, the cell and the proposal's time, so what a proposal
// does depends on nothing but the points kept before it: the output is the same whatever order
// the cells are resolved in (src/core/SAMPLER.md, "Order independence").
#pragma once

#include <pdsgen/rng.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

namespace pdsgen::detail {

class ProposalStreams {
 public:
  explicit ProposalStreams(std::uint64_t seed) : seed_key_(mix64(seed ^ 0x5851f42d4c957f2dULL)) {}

  // The key of cell c, from which the streams of its proposals derive: a visit takes it once
  // for all the proposals it resolves.
  std::uint64_t cell_key(std::int64_t c) const {
    return mix64(seed_key_ ^ mix64(static_cast<std::uint64_t>(c) + 0x632be59bd9b4e019ULL));
  }

  // The key of part p of cell c, a cell cut into 2^level parts per axis (with a map, each part
  // proposes on its own); an uncut cell's one part is the cell itself.
  std::uint64_t part_key(std::int64_t c, std::uint32_t part, int level) const {
    const std::uint64_t key = cell_key(c);
    if (level == 0) return key;
    const std::uint64_t word = (static_cast<std::uint64_t>(level) << 32) | part;
    return mix64(key ^ mix64(word + 0x9e3779b97f4a7c15ULL));
  }

  // The stream of cell c's first proposal time, and of the cell or part with this key.
  SplitMix64 first(std::int64_t c) const { return first_of(cell_key(c)); }
  static SplitMix64 first_of(std::uint64_t key) { return SplitMix64(key + kInitialKey); }

  // The stream of the proposal at `time` of the cell with this key.
  static SplitMix64 at(std::uint64_t key, double time) {
    std::uint64_t bits;
    std::memcpy(&bits, &time, sizeof bits);
    return SplitMix64(mix64(key + bits));
  }

  // The time of the next proposal after `time` at `rate`: time + Exp(rate), and strictly later,
  // so that no two proposals of a cell share a stream (an increment below the time's last bit
  // rounds up to one ulp).
  static double next_time(double time, double rate, SplitMix64& rng) {
    const double next = time + rng.exponential() / rate;
    return next > time ? next : std::nextafter(time, std::numeric_limits<double>::infinity());
  }

 private:
  // The key word of a cell's first proposal: the bits of a NaN, which no proposal time has.
  static constexpr std::uint64_t kInitialKey = 0x7ff8dead5eed0001ULL;

  std::uint64_t seed_key_;
};

}  // namespace pdsgen::detail
