cmake_minimum_required(VERSION 3.20)
project(pdsgen VERSION 0.1.0 DESCRIPTION "Tileable 2D and 3D blue-noise point sets and textures"
        LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PDSGEN_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(PDSGEN_BUILD_TOOLS "Build the benchmark programs in tools/" ${PROJECT_IS_TOP_LEVEL})
option(PDSGEN_BUILD_ANALYZE "Build and install pdsanalyze, the analysis tool" ON)

include(GNUInstallDirs)

# Flags shared by every pdsgen target, set per target (no global CMAKE_CXX_FLAGS edits).
# -ffp-contract=off: no fused multiply-adds, so results do not depend on -march (determinism).
add_library(pdsgen_flags INTERFACE)
target_compile_features(pdsgen_flags INTERFACE cxx_std_17)
target_compile_options(pdsgen_flags INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic -ffp-contract=off>)
include(cmake/pdsgen_sanitizers.cmake)  # PDSGEN_SANITIZE, PDSGEN_FUZZ

add_subdirectory(src)
include(cmake/pdsgen_install.cmake)
if(PDSGEN_BUILD_ANALYZE)
  add_subdirectory(tools/pdsanalyze)
endif()
if(PDSGEN_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(PDSGEN_BUILD_TESTS)
  if(NOT PDSGEN_BUILD_ANALYZE)
    message(FATAL_ERROR "The test suite runs pdsanalyze: -DPDSGEN_BUILD_ANALYZE=OFF needs -DPDSGEN_BUILD_TESTS=OFF")
  endif()
  enable_testing()
  add_subdirectory(tests)
endif()
