// See bench_peer_tph.h. The one translation unit that holds tph_poisson's implementation.
#include "bench_peer_tph.h"

#include <cstdlib>
#include <cstring>
#include <stdexcept>

#define TPH_POISSON_IMPLEMENTATION
#include "thinks/tph_poisson.h"

namespace pdsgen::bench {

namespace {

// Counts what tph_poisson allocates through its allocator interface (it takes no other memory).
struct Counter {
  std::size_t live = 0;
  std::size_t peak = 0;
};

void* counted_malloc(ptrdiff_t size, void* ctx) {
  auto* counter = static_cast<Counter*>(ctx);
  counter->live += static_cast<std::size_t>(size);
  if (counter->live > counter->peak) counter->peak = counter->live;
  return std::malloc(static_cast<std::size_t>(size));
}

void counted_free(void* ptr, ptrdiff_t size, void* ctx) {
  static_cast<Counter*>(ctx)->live -= static_cast<std::size_t>(size);
  std::free(ptr);
}

}  // namespace

TphResult tph_sample(int dimension, double side, double radius, std::uint64_t seed) {
  const tph_poisson_real lo[3] = {0, 0, 0};
  const tph_poisson_real hi[3] = {static_cast<tph_poisson_real>(side),
                                  static_cast<tph_poisson_real>(side),
                                  static_cast<tph_poisson_real>(side)};
  tph_poisson_args args;
  std::memset(&args, 0, sizeof args);
  args.bounds_min = lo;
  args.bounds_max = hi;
  args.radius = static_cast<tph_poisson_real>(radius);
  args.ndims = dimension;
  args.max_sample_attempts = 30;
  args.seed = seed;
  Counter counter;
  tph_poisson_allocator alloc{counted_malloc, counted_free, &counter};
  tph_poisson_sampling sampling;
  std::memset(&sampling, 0, sizeof sampling);
  if (tph_poisson_create(&args, &alloc, &sampling) != TPH_POISSON_SUCCESS) {
    throw std::runtime_error("tph_poisson_create failed");
  }
  const tph_poisson_real* samples = tph_poisson_get_samples(&sampling);
  TphResult result;
  const std::size_t values = static_cast<std::size_t>(sampling.nsamples) * dimension;
  result.positions.assign(samples, samples + values);
  tph_poisson_destroy(&sampling);
  result.peak_bytes = counter.peak;
  return result;
}

}  // namespace pdsgen::bench
