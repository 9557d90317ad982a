// The store that points and covers live in (src/core/chunked_store.h): ids in order, elements
// that never move, a full table refused, and chunks allocated in groups (one huge page each)
// laid out as single chunks would be, every element constructed and destroyed once.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <vector>

#include "chunked_store.h"

namespace {

// Counts its constructions and destructions, and holds a value to write and read back.
struct Counted {
  static inline int live = 0;
  Counted() { ++live; }
  ~Counted() { --live; }
  Counted(const Counted&) = delete;
  Counted& operator=(const Counted&) = delete;
  std::uint64_t value;
};

using Store = pdsgen::detail::ChunkedStore<Counted>;

// Adds every chunk the table holds, writes every element its id, and checks them all.
void fill_and_check(Store& store, int chunk_bits, std::uint64_t max_chunks) {
  std::vector<Counted*> first_elements;
  for (std::uint64_t k = 0; k < max_chunks; ++k) {
    const std::uint32_t id = store.add_chunk();
    REQUIRE(id == k << chunk_bits);
    for (std::uint32_t e = 0; e < store.chunk_size(); ++e) store[id + e].value = id + e;
    first_elements.push_back(&store[id]);
  }
  CHECK(store.add_chunk() == Store::kFull);
  for (std::uint32_t id = 0; id < (max_chunks << chunk_bits); ++id) {
    REQUIRE(store[id].value == id);
  }
  // Nothing moved while the store grew.
  for (std::uint64_t k = 0; k < max_chunks; ++k) {
    CHECK(&store[static_cast<std::uint32_t>(k << chunk_bits)] == first_elements[k]);
  }
}

}  // namespace

TEST_CASE("a chunked store hands out ids in order and never moves its elements", "[store]") {
  for (const int chunk_bits : {0, 3}) {
    INFO("chunk bits " << chunk_bits);
    {
      Store store(chunk_bits, 5);
      fill_and_check(store, chunk_bits, 5);
      CHECK(Counted::live == (5 << chunk_bits));
      store.clear();
      CHECK(Counted::live == 0);
      // Usable again after clear().
      CHECK(store.add_chunk() == 0);
    }
    CHECK(Counted::live == 0);
  }
}

TEST_CASE("chunks allocated in groups behave as single chunks", "[store]") {
  // 7 chunks in groups of 3: two whole groups and one cut short by the table's end.
  constexpr int kChunkBits = 2;
  constexpr std::uint64_t kChunks = 7;
  constexpr std::size_t kGroup = 3;
  {
    Store store(kChunkBits, kChunks, kGroup);
    fill_and_check(store, kChunkBits, kChunks);
    // Every chunk table entry was constructed, none of the group's unused tail.
    CHECK(Counted::live == static_cast<int>(kChunks << kChunkBits));
    // A group is one block: its chunks follow one another, and it starts a huge page.
    for (std::uint64_t k = 0; k < kChunks; ++k) {
      const Counted* chunk = &store[static_cast<std::uint32_t>(k << kChunkBits)];
      if (k % kGroup == 0) {
        CHECK(reinterpret_cast<std::uintptr_t>(chunk) % pdsgen::detail::kHugePageBytes == 0);
      } else {
        const Counted* previous = &store[static_cast<std::uint32_t>((k - 1) << kChunkBits)];
        CHECK(chunk == previous + store.chunk_size());
      }
    }
    store.clear();
    CHECK(Counted::live == 0);
    fill_and_check(store, kChunkBits, kChunks);
  }
  CHECK(Counted::live == 0);
}
