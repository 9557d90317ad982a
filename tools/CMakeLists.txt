# Benchmark programs. Not installed and not part of the library: they measure pdsgen against a
# baseline written for the comparison (see bench_sampler.cpp for how to run them).
# The heap is counted by the test suite's counting allocator (one copy, tests/helpers).
add_executable(pdsgen_bench
  bench_sampler.cpp
  bridson_baseline.cpp
  ${PROJECT_SOURCE_DIR}/tests/helpers/counting_new.cpp
)
target_include_directories(pdsgen_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests/helpers)
target_link_libraries(pdsgen_bench PRIVATE pdsgen::core_internal pdsgen_flags)
# A peer for the side-by-side table (bench_sampler.cpp, "Peers"): the directory of a copy of
# thinks/tph_poisson that you fetched yourself, holding thinks/tph_poisson.h. Empty: no peer.
set(PDSGEN_BENCH_TPH_POISSON "" CACHE PATH "Directory holding thinks/tph_poisson.h (optional)")
if(PDSGEN_BENCH_TPH_POISSON)
  if(NOT EXISTS "${PDSGEN_BENCH_TPH_POISSON}/thinks/tph_poisson.h")
    message(FATAL_ERROR "PDSGEN_BENCH_TPH_POISSON: no thinks/tph_poisson.h in ${PDSGEN_BENCH_TPH_POISSON}")
  endif()
  target_sources(pdsgen_bench PRIVATE bench_peer_tph.cpp)
  target_include_directories(pdsgen_bench SYSTEM PRIVATE "${PDSGEN_BENCH_TPH_POISSON}")
  target_compile_definitions(pdsgen_bench PRIVATE PDSGEN_BENCH_HAVE_TPH=1)
endif()
# The mask benchmark's quality table uses pdsanalyze's mask metrics (standard library only).
if(TARGET pdsanalyze_metrics)
  add_executable(pdsgen_bench_masks
    bench_masks.cpp
    void_and_cluster_reference.cpp
  )
  target_link_libraries(pdsgen_bench_masks PRIVATE pdsgen::core_internal pdsanalyze_metrics
                        pdsgen_flags)
endif()
