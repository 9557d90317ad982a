# Tests of the rasterizers and dither masks (core) and of their command-line wiring: --mask
# distance/cells/threshold, --channels, --input. The quality regression runs 256^2 masks and
# takes a few seconds; everything else uses small sizes.
find_package(OpenImageIO REQUIRED)
pdsgen_drop_missing_includes(OpenImageIO::OpenImageIO)
# The engine-style readers of raw_images.cpp, linked here only: libpng, libtiff, OpenEXR.
find_package(PNG REQUIRED)
find_package(TIFF REQUIRED)
find_package(OpenEXR CONFIG REQUIRED)

add_executable(pdsgen_mask_tests
  ../cli/catch_main.cpp
  ../cli/harness.cpp
  mask_metrics.cpp
  raw_images.cpp
  test_mask_channels.cpp
  test_mask_cli.cpp
  test_mask_input.cpp
  test_mask_raster.cpp
  test_mask_threshold.cpp
  test_mask_threads.cpp
  test_nearest_points.cpp
)
target_include_directories(pdsgen_mask_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../cli
                           ${PROJECT_SOURCE_DIR}/src/core)
target_link_libraries(pdsgen_mask_tests PRIVATE pdsgen_cli_lib pdsgen::io pdsgen::core_internal
                      OpenImageIO::OpenImageIO PNG::PNG TIFF::TIFF OpenEXR::OpenEXR
                      Catch2::Catch2 nlohmann_json::nlohmann_json pdsgen_flags)
catch_discover_tests(pdsgen_mask_tests TEST_PREFIX "masks." PROPERTIES LABELS masks)

# The same property as a consumer's fresh Python sees it: pypng, no OpenImageIO, no alpha
# handling. Needs an interpreter with pytest and png (Debian: python3-pytest, python3-png).
include(${PROJECT_SOURCE_DIR}/cmake/pdsgen_test_python.cmake)
pdsgen_find_test_python(PDSGEN_PNG_PYTHON "pytest, png"
                        "Python 3 with pytest and png, for the PNG channel test")
if(PDSGEN_PNG_PYTHON)
  add_test(NAME masks.png_channels_read_by_pypng
           COMMAND ${CMAKE_COMMAND} -E env PDSGEN=$<TARGET_FILE:pdsgen>
                   ${PDSGEN_PNG_PYTHON} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_png_channels.py)
else()
  # Registered anyway, so a missing module shows up as a failure rather than a silent gap.
  add_test(NAME masks.png_channels_read_by_pypng COMMAND ${CMAKE_COMMAND} -E echo
           "no python3 with pytest and png found; set PDSGEN_PNG_PYTHON")
  set_tests_properties(masks.png_channels_read_by_pypng PROPERTIES WILL_FAIL TRUE)
endif()
set_tests_properties(masks.png_channels_read_by_pypng PROPERTIES LABELS masks)
