# Fuzzing. Every build: pdsgen_fuzz_regressions replays data/fuzz/ (the seed corpora
# and data/fuzz/regressions/, inputs of crashes found and fixed) through the targets, one CTest
# test per target (label fuzz). With -DPDSGEN_FUZZ=ON (clang): one libFuzzer executable per
# target, fuzz_<target>, to run by hand or from .ci/run, e.g.
#   build-sanitize/tests/fuzz/fuzz_point_ply -max_total_time=60 -dict=data/fuzz/ply.dict CORPUS
if(NOT TARGET pdsanalyze_cli)
  return()  # the mask and pdsanalyze targets need pdsanalyze (PDSGEN_BUILD_ANALYZE)
endif()

find_package(OpenImageIO REQUIRED)
pdsgen_drop_missing_includes(OpenImageIO::OpenImageIO)  # defined in src/CMakeLists.txt
add_library(pdsgen_fuzz_targets STATIC targets.cpp)
target_link_libraries(pdsgen_fuzz_targets PUBLIC pdsgen_cli_lib pdsanalyze_cli pdsanalyze_io
                      pdsgen::io PRIVATE OpenImageIO::OpenImageIO pdsgen_flags)
target_include_directories(pdsgen_fuzz_targets PRIVATE ${PROJECT_SOURCE_DIR}/tools/pdsanalyze)

add_executable(pdsgen_fuzz_regressions regressions.cpp)
target_link_libraries(pdsgen_fuzz_regressions PRIVATE pdsgen_fuzz_targets pdsgen_flags)

# Named tests of the cases fuzzing and review found (Catch2, one CTest test per case).
find_package(Catch2 REQUIRED)
find_package(OpenEXR REQUIRED)  # the library's version: which compressions it decodes
include(Catch)
add_executable(pdsgen_fuzz_tests ${PROJECT_SOURCE_DIR}/tests/helpers/catch_main.cpp
                                 test_reader_limits.cpp)
target_link_libraries(pdsgen_fuzz_tests PRIVATE pdsanalyze_io pdsgen::io Catch2::Catch2
                      OpenImageIO::OpenImageIO OpenEXR::OpenEXRCore pdsgen_flags)
target_include_directories(pdsgen_fuzz_tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/pdsanalyze)
target_compile_definitions(pdsgen_fuzz_tests PRIVATE PDSGEN_FUZZ_DATA="${PROJECT_SOURCE_DIR}/data/fuzz")
catch_discover_tests(pdsgen_fuzz_tests TEST_PREFIX "fuzz." PROPERTIES LABELS fuzz)

set(PDSGEN_FUZZ_TARGETS point_text point_ply point_npy mask_image pdsgen_args pdsanalyze_args)
set(corpora ${PROJECT_SOURCE_DIR}/data/fuzz)
foreach(target IN LISTS PDSGEN_FUZZ_TARGETS)
  add_test(NAME fuzz.regressions.${target}
           COMMAND pdsgen_fuzz_regressions ${target} ${corpora}/${target}
                   ${corpora}/regressions/${target})
  set_tests_properties(fuzz.regressions.${target} PROPERTIES LABELS fuzz)
  if(PDSGEN_SANITIZE)
    # Leaks inside OpenImageIO that the corpus shows (see lsan.supp). The suppressions match
    # only full allocation stacks: OpenImageIO and libstdc++ have no frame pointers.
    set_tests_properties(fuzz.regressions.${target} PROPERTIES ENVIRONMENT_MODIFICATION
      "LSAN_OPTIONS=set:suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp;ASAN_OPTIONS=string_append::fast_unwind_on_malloc=0")
  endif()
endforeach()

if(PDSGEN_FUZZ)
  # Coverage feedback from the code under test (the parsers and the CLI libraries; the core,
  # which the slow statistical tests exercise, stays uninstrumented).
  foreach(library pdsgen_io pdsgen_cli_lib pdsanalyze_io pdsanalyze_cli pdsgen_fuzz_targets)
    target_compile_options(${library} PRIVATE -fsanitize=fuzzer-no-link)
  endforeach()
  foreach(target IN LISTS PDSGEN_FUZZ_TARGETS)
    add_executable(fuzz_${target} fuzz_main.cpp)
    target_compile_definitions(fuzz_${target} PRIVATE PDSGEN_FUZZ_TARGET=${target})
    target_link_libraries(fuzz_${target} PRIVATE pdsgen_fuzz_targets pdsgen_flags)
    target_compile_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
    target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
endif()
