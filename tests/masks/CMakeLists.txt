# Tests of the rasterizers and dither masks (core) and of their command-line wiring: --mask
# distance/cells/threshold, --channels, --input. The quality regression runs 256^2 masks and
# takes a few seconds; everything else uses small sizes.
find_package(OpenImageIO REQUIRED)
pdsgen_drop_missing_includes(OpenImageIO::OpenImageIO)

add_executable(pdsgen_mask_tests
  ../cli/catch_main.cpp
  ../cli/harness.cpp
  mask_metrics.cpp
  test_mask_cli.cpp
  test_mask_input.cpp
  test_mask_raster.cpp
  test_mask_threshold.cpp
  test_nearest_points.cpp
)
target_include_directories(pdsgen_mask_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../cli
                           ${PROJECT_SOURCE_DIR}/src/core)
target_link_libraries(pdsgen_mask_tests PRIVATE pdsgen_cli_lib pdsgen::io
                      OpenImageIO::OpenImageIO Catch2::Catch2 pdsgen_flags)
catch_discover_tests(pdsgen_mask_tests TEST_PREFIX "masks." PROPERTIES LABELS masks)
