# Tests of the pdsgen command line and the I/O library: in-process CLI parsing and runs, every
# output format read back and compared with the sampler's points, failure paths, the man page,
# the real executable's exit codes, and a consumer project built against an installed tree.
find_package(OpenImageIO REQUIRED)
pdsgen_drop_missing_includes(OpenImageIO::OpenImageIO)

add_executable(pdsgen_cli_tests
  catch_main.cpp
  harness.cpp
  test_cli_density.cpp
  test_cli_help.cpp
  test_cli_options.cpp
  test_cli_run.cpp
  test_io_failures.cpp
  test_io_images.cpp
  test_io_points.cpp
)
target_link_libraries(pdsgen_cli_tests PRIVATE pdsgen_cli_lib pdsgen::io
                      OpenImageIO::OpenImageIO Catch2::Catch2 nlohmann_json::nlohmann_json
                      pdsgen_flags)
target_compile_definitions(pdsgen_cli_tests PRIVATE
  PDSGEN_MAN_PAGE="${PROJECT_SOURCE_DIR}/man/pdsgen.1")
catch_discover_tests(pdsgen_cli_tests TEST_PREFIX "cli." PROPERTIES LABELS cli)

# Start-up cost and the image module, measured on the real executable. RUN_SERIAL: CPU and
# memory of one child process, not of a machine that ctest -j fills.
add_executable(pdsgen_startup_tests catch_main.cpp test_startup.cpp)
target_link_libraries(pdsgen_startup_tests PRIVATE Catch2::Catch2 pdsgen_flags)
target_compile_definitions(pdsgen_startup_tests PRIVATE PDSGEN_EXECUTABLE="$<TARGET_FILE:pdsgen>"
                           PDSANALYZE_EXECUTABLE="$<TARGET_FILE:pdsanalyze>")
add_dependencies(pdsgen_startup_tests pdsgen pdsanalyze)
# Sanitizer runtimes cost more than the whole budget: there, only the module's behaviour; their
# leak check at exit needs a thread, which the [threads] cases forbid; and their shadow memory
# needs more address space than the [limits] case allows.
if(PDSGEN_SANITIZE)
  set(startup_spec "~[cost]~[threads]~[limits]")
else()
  set(startup_spec "")
endif()
catch_discover_tests(pdsgen_startup_tests TEST_PREFIX "cli." TEST_SPEC ${startup_spec}
                     PROPERTIES LABELS cli RUN_SERIAL TRUE)

# The real executable, as a shell or a build system sees it.
add_test(NAME cli.has_help COMMAND pdsgen --help)
add_test(NAME cli.version COMMAND pdsgen --version)
set_tests_properties(cli.version PROPERTIES
  PASS_REGULAR_EXPRESSION "^pdsgen ${PROJECT_VERSION}\n$")
add_test(NAME cli.exit_codes
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/cli_exit_codes.sh $<TARGET_FILE:pdsgen>)

# Install into a scratch prefix, then configure, build and run tests/consumer against it.
add_test(NAME cli.install_and_consume
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR}/tests/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
                 -DGENERATOR=${CMAKE_GENERATOR}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 "-DPYTHON=$<$<TARGET_EXISTS:pdsgen_python>:${Python_EXECUTABLE}>"
                 -DPYTHON_SITE=${PDSGEN_PYTHON_INSTALL_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.cmake)
set_tests_properties(cli.has_help cli.version cli.exit_codes cli.install_and_consume
                     PROPERTIES LABELS cli)
