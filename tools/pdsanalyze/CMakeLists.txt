# pdsanalyze: the analysis tool. Three layers, dependencies pointing one way:
#   pdsanalyze_metrics  the metrics and FFTs (standard library only; reusable by other tools)
#   pdsanalyze_io       mask images and pictures (fmt; OpenImageIO only in the image module, see
#                       below); point lists are read by pdsgen::io (pdsgen/io/read_points.h),
#                       the parser pdsgen --input uses
#   pdsanalyze          the CLI (CLI11 and the toolkit it shares with pdsgen, src/cli/toolkit)
add_library(pdsanalyze_metrics STATIC
  fft.cpp
  metrics_mask.cpp
  metrics_points.cpp
  voronoi.cpp
)
target_include_directories(pdsanalyze_metrics PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pdsanalyze_metrics PUBLIC pdsgen::core_internal PRIVATE pdsgen_flags)

find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)

add_library(pdsanalyze_io STATIC
  images.cpp
  plots.cpp
  report.cpp
)
target_include_directories(pdsanalyze_io PRIVATE ${PROJECT_SOURCE_DIR}/src/io)
target_link_libraries(pdsanalyze_io PUBLIC pdsanalyze_metrics pdsgen::io PRIVATE fmt::fmt
                      pdsgen_flags)

# OpenImageIO's side (the picture writers; masks are decoded by pdsgen's side) is part of
# pdsgen's image module (src/CMakeLists.txt), loaded with dlopen only by runs that read or write an image:
# OpenImageIO's dependencies start threads while they load and take a few hundred MB of
# address space, which a point-list run then does without (ulimit -u, ulimit -v).
target_sources(pdsgen_image PRIVATE image_codec.cpp)
target_include_directories(pdsgen_image PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

add_library(pdsanalyze_cli STATIC cli.cpp)
target_link_libraries(pdsanalyze_cli PUBLIC pdsanalyze_io pdsgen_cli_toolkit PRIVATE pdsgen_flags)

add_executable(pdsanalyze main.cpp)
target_link_libraries(pdsanalyze PRIVATE pdsanalyze_cli pdsgen_interrupt pdsgen_flags)

install(TARGETS pdsanalyze RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${PROJECT_SOURCE_DIR}/man/pdsanalyze.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
