# pdsanalyze: the analysis tool of issue 4. Three layers, dependencies pointing one way:
#   pdsanalyze_metrics  the metrics and FFTs (standard library only; reusable by other tools)
#   pdsanalyze_io       mask images and pictures (OpenImageIO, fmt); point lists are read by
#                       pdsgen::io (src/io/read_points.h), the parser pdsgen --input uses
#   pdsanalyze          the CLI (CLI11)
add_library(pdsanalyze_metrics STATIC
  fft.cpp
  metrics_mask.cpp
  metrics_points.cpp
  voronoi.cpp
)
target_include_directories(pdsanalyze_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pdsanalyze_metrics PUBLIC pdsgen::core PRIVATE pdsgen_flags)

find_package(fmt REQUIRED)
find_package(OpenImageIO REQUIRED)
find_package(CLI11 REQUIRED)
# Debian 12's OpenImageIO config lists /usr/include/opencv4, which does not exist; imported
# targets are per directory, so this directory's copy needs the same repair as src/'s.
if(NOT COMMAND pdsgen_drop_missing_includes
   AND EXISTS ${PROJECT_SOURCE_DIR}/cmake/pdsgen_drop_missing_includes.cmake)
  include(${PROJECT_SOURCE_DIR}/cmake/pdsgen_drop_missing_includes.cmake)
endif()
if(COMMAND pdsgen_drop_missing_includes)
  pdsgen_drop_missing_includes(OpenImageIO::OpenImageIO)
else()
  get_target_property(oiio_includes OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
  if(oiio_includes)
    set(kept "")
    foreach(dir IN LISTS oiio_includes)
      if(dir MATCHES "^\\$<" OR EXISTS "${dir}")
        list(APPEND kept "${dir}")
      endif()
    endforeach()
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${kept}")
  endif()
endif()

add_library(pdsanalyze_io STATIC
  image_headers.cpp
  images.cpp
  plots.cpp
  report.cpp
)
target_link_libraries(pdsanalyze_io PUBLIC pdsanalyze_metrics pdsgen::io PRIVATE fmt::fmt
                      pdsgen_image_io OpenImageIO::OpenImageIO pdsgen_flags)

add_library(pdsanalyze_cli STATIC cli.cpp)
target_link_libraries(pdsanalyze_cli PUBLIC pdsanalyze_io PRIVATE CLI11::CLI11 pdsgen_flags)

add_executable(pdsanalyze main.cpp)
target_link_libraries(pdsanalyze PRIVATE pdsanalyze_cli pdsgen_interrupt pdsgen_flags)

install(TARGETS pdsanalyze RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/man/pdsanalyze.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
