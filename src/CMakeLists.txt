# Core library: the sampler and everything that needs only the standard library.
add_library(pdsgen_core
  core/mask_raster.cpp
  core/mask_threshold.cpp
  core/nearest_points.cpp
  core/sampler.cpp
)
add_library(pdsgen::core ALIAS pdsgen_core)
set_target_properties(pdsgen_core PROPERTIES OUTPUT_NAME pdsgen EXPORT_NAME core)
target_include_directories(pdsgen_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(pdsgen_core PRIVATE pdsgen_flags)
target_compile_features(pdsgen_core PUBLIC cxx_std_17)

# I/O library: point-list formats and images (OpenImageIO), for the pdsgen executable; the core
# stays free of file formats. Not installed.
find_package(fmt REQUIRED)
find_package(OpenImageIO REQUIRED)
include(${PROJECT_SOURCE_DIR}/cmake/pdsgen_drop_missing_includes.cmake)
pdsgen_drop_missing_includes(OpenImageIO::OpenImageIO)
add_library(pdsgen_io STATIC
  io/byte_size.cpp
  io/file_writer.cpp
  io/formats.cpp
  io/image_writer.cpp
  io/json.cpp
  io/output.cpp
  io/point_json.cpp
  io/point_npy.cpp
  io/point_ply.cpp
  io/point_text.cpp
  io/provenance.cpp
  io/read_points.cpp
  io/slice_counter.cpp
  io/staged_files.cpp
  io/staged_image.cpp
  io/standard_output.cpp
  io/temporary_files.cpp
)
add_library(pdsgen::io ALIAS pdsgen_io)
# io/ itself is public for read_points.h and slice_counter.h, which only the two CLIs use
# (pdsgen_io is not installed).
target_include_directories(pdsgen_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/io/include
                           ${CMAKE_CURRENT_SOURCE_DIR}/io)
target_link_libraries(pdsgen_io PUBLIC pdsgen::core PRIVATE fmt::fmt OpenImageIO::OpenImageIO
                      pdsgen_flags)

# The interrupt watcher of pdsgen's and pdsanalyze's main() (SIGINT/SIGTERM remove the live
# temporaries); a library of its own so that neither the core nor pdsgen_io depends on it.
find_package(Threads REQUIRED)
add_library(pdsgen_interrupt STATIC interrupt/interrupt.cpp)
target_include_directories(pdsgen_interrupt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/interrupt)
target_link_libraries(pdsgen_interrupt PUBLIC pdsgen::io PRIVATE Threads::Threads pdsgen_flags)

# Command-line tool: parses options into a struct and calls the library.
find_package(CLI11 REQUIRED)
add_library(pdsgen_cli_lib STATIC
  cli/command_line.cpp
  cli/diagnostics.cpp
  cli/float_rounding.cpp
  cli/job_memory.cpp
  cli/options.cpp
  cli/progress.cpp
  cli/run.cpp
  cli/summary.cpp
)
target_include_directories(pdsgen_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(pdsgen_cli_lib PUBLIC pdsgen::core pdsgen::io pdsgen_interrupt CLI11::CLI11
                      fmt::fmt PRIVATE pdsgen_flags)
target_compile_definitions(pdsgen_cli_lib PUBLIC PDSGEN_VERSION="${PROJECT_VERSION}")

add_executable(pdsgen cli/main.cpp)
target_link_libraries(pdsgen PRIVATE pdsgen_cli_lib pdsgen_flags)
