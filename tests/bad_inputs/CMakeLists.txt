# The table of bad inputs: options, oversize jobs and malformed files for pdsgen and
# pdsanalyze, in process, with operator new counted (hence an executable of its own).
add_executable(pdsgen_bad_input_tests
  ../cli/catch_main.cpp
  ../cli/harness.cpp
  ../helpers/counting_new.cpp
  test_bad_inputs.cpp
)
target_include_directories(pdsgen_bad_input_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../cli
                           ${CMAKE_CURRENT_SOURCE_DIR}/../helpers)
target_link_libraries(pdsgen_bad_input_tests PRIVATE pdsgen_cli_lib pdsanalyze_cli
                      Catch2::Catch2 pdsgen_flags)
target_compile_definitions(pdsgen_bad_input_tests PRIVATE PDSGEN_TIME_BOUNDS=${PDSGEN_TIME_BOUNDS})
catch_discover_tests(pdsgen_bad_input_tests TEST_PREFIX "bad_inputs." PROPERTIES LABELS unit)
