# Benchmark programs. Not installed and not part of the library: they measure pdsgen against a
# baseline written for the comparison (see bench_sampler.cpp for how to run them).
add_executable(pdsgen_bench
  bench_sampler.cpp
  bridson_baseline.cpp
)
target_link_libraries(pdsgen_bench PRIVATE pdsgen::core pdsgen_flags)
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
add_subdirectory(pdsanalyze)
add_executable(pdsgen_bench_masks
  bench_masks.cpp
  void_and_cluster_reference.cpp
)
# The quality table uses pdsanalyze's mask metrics (standard library only).
target_link_libraries(pdsgen_bench_masks PRIVATE pdsgen::core pdsanalyze_metrics pdsgen_flags)
