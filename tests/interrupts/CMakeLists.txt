# Interrupted and failing runs: the real pdsgen and pdsanalyze executables run as child
# processes, get SIGINT/SIGTERM while sampling, rasterizing or writing, a file-size limit, or their
# output directory removed, and must end within a second leaving no partial or temporary file.
# Each of those takes a few seconds of CPU (the jobs must be long enough to interrupt). Beside
# them, in process, the registry of live temporaries that the interrupt watcher empties.
add_executable(pdsgen_interrupt_tests ${PROJECT_SOURCE_DIR}/tests/cli/catch_main.cpp
                                      test_interrupts.cpp test_temporary_files.cpp)
target_link_libraries(pdsgen_interrupt_tests PRIVATE pdsgen::io Catch2::Catch2 pdsgen_flags)
target_compile_definitions(pdsgen_interrupt_tests PRIVATE
  PDSGEN_EXECUTABLE="$<TARGET_FILE:pdsgen>"
  PDSANALYZE_EXECUTABLE="$<TARGET_FILE:pdsanalyze>" PDSGEN_TIME_BOUNDS=${PDSGEN_TIME_BOUNDS})
add_dependencies(pdsgen_interrupt_tests pdsgen pdsanalyze)
if(PDSGEN_SANITIZE)
  target_compile_definitions(pdsgen_interrupt_tests PRIVATE PDSGEN_SANITIZED)
endif()
# RUN_SERIAL: the latency bound is about this process and its child, not about a machine that
# ctest -j fills with other tests at the same time.
catch_discover_tests(pdsgen_interrupt_tests TEST_PREFIX "interrupts."
                     PROPERTIES LABELS "interrupts;unit" RUN_SERIAL TRUE TIMEOUT 300)
