# Core library: the sampler and everything that needs only the standard library.
add_library(pdsgen_core
  core/mask_raster.cpp
  core/mask_threshold.cpp
  core/nearest_points.cpp
  core/parallel.cpp
  core/sampler.cpp
  core/sampler_spacing.cpp
  core/sampler_params.cpp
)
add_library(pdsgen::core ALIAS pdsgen_core)
set_target_properties(pdsgen_core PROPERTIES OUTPUT_NAME pdsgen EXPORT_NAME core)
# pdsgen/version.h is generated from the project version into the build tree (and installed).
configure_file(include/pdsgen/version.h.in ${PROJECT_BINARY_DIR}/include/pdsgen/version.h @ONLY)
target_include_directories(pdsgen_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_include_directories(pdsgen_core PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/core/internal)
# Threads: the sampler, the rasterizers and masks run on several (std::thread).
find_package(Threads REQUIRED)
target_link_libraries(pdsgen_core PUBLIC Threads::Threads PRIVATE pdsgen_flags)
target_compile_features(pdsgen_core PUBLIC cxx_std_17)
# The core's internal headers (core/internal/pdsgen: the random number generator, describe_bytes,
# the mask kernels) for the rest of this project; not installed, no part of the API.
add_library(pdsgen_core_internal INTERFACE)
add_library(pdsgen::core_internal ALIAS pdsgen_core_internal)
target_include_directories(pdsgen_core_internal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/core/internal)
target_link_libraries(pdsgen_core_internal INTERFACE pdsgen::core)

# I/O library: point-list formats and the planning and rasterizing of images, for the pdsgen
# executable; the core stays free of file formats. Not installed. Images are encoded by the
# image module below, which pdsgen_io loads only when it writes one (io/image_module.h).
find_package(fmt REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)  # Debian nlohmann-json3-dev: JSON strings (io/json.cpp)
find_package(OpenImageIO REQUIRED)
include(${PROJECT_SOURCE_DIR}/cmake/pdsgen_drop_missing_includes.cmake)
pdsgen_drop_missing_includes(OpenImageIO::OpenImageIO)
add_library(pdsgen_io STATIC
  io/atlas.cpp
  io/file_writer.cpp
  io/formats.cpp
  io/image_loader.cpp
  io/json.cpp
  io/output.cpp
  io/point_json.cpp
  io/point_npy.cpp
  io/point_ply.cpp
  io/point_text.cpp
  io/provenance.cpp
  io/read_image.cpp
  io/read_points.cpp
  io/slice_counter.cpp
  io/staged_files.cpp
  io/standard_output.cpp
  io/temporary_files.cpp
  io/test_hold.cpp
  io/text_file.cpp
)
add_library(pdsgen::io ALIAS pdsgen_io)
# Users see io/include/pdsgen/io only; the headers beside the sources are the library's own.
target_include_directories(pdsgen_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/io/include PRIVATE
                           ${CMAKE_CURRENT_SOURCE_DIR}/io)
target_link_libraries(pdsgen_io PUBLIC pdsgen::core_internal PRIVATE fmt::fmt nlohmann_json::nlohmann_json
                      ${CMAKE_DL_LIBS} pdsgen_flags)

# The image module, pdsgen_image.so: the OpenImageIO writers, loaded with dlopen from
# LIBDIR/pdsgen, found relative to the executable (the install layout's BINDIR -> LIBDIR/pdsgen,
# and in the build tree LIBDIR/pdsgen of the build directory, where it is built).
# It also decodes images (io/image_decoder.cpp: pdsgen's maps, pdsanalyze's masks).
# It compiles provenance.cpp and staged_image.cpp (OpenImageIO output through a checked
# descriptor, pdsgen/io/staged_image.h) itself rather than linking pdsgen_io, which depends on
# the module being built; open_temporary() comes from the loading process (image_module.cpp).
# pdsanalyze adds its own side (tools/pdsanalyze/CMakeLists.txt), a second entry point.
add_library(pdsgen_image MODULE io/image_decoder.cpp io/image_headers.cpp io/image_module.cpp
            io/image_writer.cpp io/provenance.cpp io/staged_image.cpp)
set_target_properties(pdsgen_image PROPERTIES PREFIX "" OUTPUT_NAME pdsgen_image
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/pdsgen
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
target_include_directories(pdsgen_image PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/io/include
                           ${CMAKE_CURRENT_SOURCE_DIR}/io)
# OpenEXR's core library checks OpenEXR headers before OpenImageIO decodes (io/image_headers.cpp).
find_package(OpenEXR REQUIRED)
target_link_libraries(pdsgen_image PRIVATE pdsgen::core_internal fmt::fmt OpenImageIO::OpenImageIO
                      OpenEXR::OpenEXRCore pdsgen_flags)
foreach(library pdsgen_core pdsgen_io)
  set_target_properties(${library} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()
file(RELATIVE_PATH image_module_from_bindir ${CMAKE_INSTALL_FULL_BINDIR}
     ${CMAKE_INSTALL_FULL_LIBDIR}/pdsgen/pdsgen_image.so)
set_source_files_properties(io/image_loader.cpp PROPERTIES COMPILE_DEFINITIONS
  "PDSGEN_IMAGE_MODULE_FROM_BINDIR=\"${image_module_from_bindir}\";PDSGEN_IMAGE_MODULE_FROM_PREFIX=\"${CMAKE_INSTALL_LIBDIR}/pdsgen/pdsgen_image.so\"")
# Whatever links pdsgen_io can write images, so the module is built first.
add_dependencies(pdsgen_io pdsgen_image)

# The interrupt watcher of pdsgen's and pdsanalyze's main() (SIGINT/SIGTERM remove the live
# temporaries); a library of its own so that neither the core nor pdsgen_io depends on it.
find_package(Threads REQUIRED)
add_library(pdsgen_interrupt STATIC interrupt/interrupt.cpp)
target_include_directories(pdsgen_interrupt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/interrupt)
target_link_libraries(pdsgen_interrupt PUBLIC pdsgen::io PRIVATE Threads::Threads pdsgen_flags)

# The toolkit of both command lines (pdsgen and pdsanalyze): exit codes, the one-line reporter
# and the field-to-option mapping, option values (numbers, --tile, sizes, enumerated names).
find_package(CLI11 REQUIRED)
add_library(pdsgen_cli_toolkit STATIC
  cli/toolkit/arguments.cpp
  cli/toolkit/byte_size.cpp
  cli/toolkit/reporter.cpp
)
target_include_directories(pdsgen_cli_toolkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli/toolkit)
target_link_libraries(pdsgen_cli_toolkit PUBLIC pdsgen::io CLI11::CLI11 PRIVATE pdsgen_flags)
set_target_properties(pdsgen_cli_toolkit PROPERTIES POSITION_INDEPENDENT_CODE ON)

# Command-line tool: parses options into a struct and calls the library.
add_library(pdsgen_cli_lib STATIC
  cli/command_line.cpp
  cli/diagnostics.cpp
  cli/float_rounding.cpp
  cli/job_memory.cpp
  cli/options.cpp
  cli/progress.cpp
  cli/run.cpp
  cli/spacing_map.cpp
  cli/summary.cpp
)
target_include_directories(pdsgen_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cli)
target_link_libraries(pdsgen_cli_lib PUBLIC pdsgen::core_internal pdsgen::io pdsgen_cli_toolkit
                      pdsgen_interrupt fmt::fmt PRIVATE pdsgen_flags)

add_executable(pdsgen cli/main.cpp)
target_link_libraries(pdsgen PRIVATE pdsgen_cli_lib pdsgen_flags)
add_subdirectory(python)
