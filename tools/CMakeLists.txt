# Benchmark programs. Not installed and not part of the library: they measure pdsgen against a
# baseline written for the comparison (see bench_sampler.cpp for how to run them).
add_executable(pdsgen_bench
  bench_sampler.cpp
  bridson_baseline.cpp
)
target_link_libraries(pdsgen_bench PRIVATE pdsgen::core pdsgen_flags)
add_subdirectory(pdsanalyze)
add_executable(pdsgen_bench_masks
  bench_masks.cpp
  void_and_cluster_reference.cpp
)
# The quality table uses pdsanalyze's mask metrics (standard library only).
target_link_libraries(pdsgen_bench_masks PRIVATE pdsgen::core pdsanalyze_metrics pdsgen_flags)
