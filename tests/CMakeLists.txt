# pdsgen's test suite: Catch2 unit and property tests of the core (one CTest test per test case),
# and the maximality check, a C++ point dumper read by a SciPy script.
#   ctest                       everything (the [statistical] tests dominate the runtime)
#   ctest -LE statistical       the quick tests only
find_package(Catch2 REQUIRED)
# Tests parse the JSON pdsgen and pdsanalyze write (a strict parser: invalid UTF-8 fails).
find_package(nlohmann_json 3.10 REQUIRED)
include(Catch)
add_subdirectory(cli)

add_library(pdsgen_test_reference STATIC helpers/naive_rsa.cpp)
target_include_directories(pdsgen_test_reference PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pdsgen_test_reference PRIVATE pdsgen_flags)

add_executable(pdsgen_tests
  helpers/catch_main.cpp
  test_rng.cpp
  test_sampler.cpp
  test_sampler_statistics.cpp
  test_sampler_spacing.cpp
  test_cover_geometry.cpp
  test_packed_cover.cpp
  test_box_mask.cpp
  test_sampler_model.cpp
  test_cell_parts.cpp
  test_plain_exp.cpp
  test_chunked_store.cpp
)
# The core's own units (cover_geometry.h, packed_cover.h, box_mask.h, cell_parts.h, plain_exp.h,
# sampler_model.h, chunked_store.h) by name, from its source folder.
target_include_directories(pdsgen_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/core)
target_link_libraries(pdsgen_tests PRIVATE pdsgen::core_internal pdsgen_test_reference Catch2::Catch2
                                           pdsgen_flags)

# Two registrations so the statistical tests can be selected or skipped by label; both sets are
# part of `ctest`.
catch_discover_tests(pdsgen_tests
  TEST_SPEC "~[statistical]"
  TEST_LIST pdsgen_unit_tests
  PROPERTIES LABELS unit)
catch_discover_tests(pdsgen_tests
  TEST_SPEC "[statistical]"
  TEST_LIST pdsgen_statistical_tests
  PROPERTIES LABELS statistical TIMEOUT 3600)

# Threads in the core (tests/test_threads.cpp): core only, so that a ThreadSanitizer build of
# it alone is quick (.ci/run).
add_executable(pdsgen_thread_tests helpers/catch_main.cpp test_threads.cpp test_sampler_threads.cpp)
target_include_directories(pdsgen_thread_tests PRIVATE ${PROJECT_SOURCE_DIR}/src/core)
target_link_libraries(pdsgen_thread_tests PRIVATE pdsgen::core_internal Catch2::Catch2 pdsgen_flags)
catch_discover_tests(pdsgen_thread_tests TEST_PREFIX "threads." PROPERTIES LABELS unit)

# The memory estimate against the sampler's real heap peak: its own executable, because it
# replaces operator new to count the bytes.
add_executable(pdsgen_memory_tests helpers/catch_main.cpp test_memory_estimate.cpp
               helpers/counting_new.cpp)
target_include_directories(pdsgen_memory_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}
                                                   ${PROJECT_SOURCE_DIR}/src/core)
target_link_libraries(pdsgen_memory_tests PRIVATE pdsgen::core_internal Catch2::Catch2 pdsgen_flags)
catch_discover_tests(pdsgen_memory_tests TEST_PREFIX "memory." PROPERTIES LABELS unit)

# Maximality: the checker needs NumPy and SciPy. A pyenv or virtualenv python3 on PATH often
# lacks them while the system one has them (Debian: python3-numpy, python3-scipy), so take the
# first interpreter that imports both.
add_executable(pdsgen_dump_points helpers/dump_points.cpp)
target_link_libraries(pdsgen_dump_points PRIVATE pdsgen::core_internal pdsgen_flags)

include(${PROJECT_SOURCE_DIR}/cmake/pdsgen_test_python.cmake)
pdsgen_find_test_python(PDSGEN_TEST_PYTHON "numpy, scipy.spatial"
                        "Python 3 with NumPy and SciPy, for the maximality tests")

set(check_maximal ${CMAKE_CURRENT_SOURCE_DIR}/helpers/check_maximal.py)
# name, then the checker's arguments: DIM BOUNDARY EXTENT... RADIUS FIRST_SEED SEEDS CONTROLS.
set(maximal_cases
  "maximal.2d_periodic_40x17.5|2 periodic 40 17.5 1 1 40 3"
  "maximal.2d_periodic_64x64_r2|2 periodic 64 64 2 100 10 1"
  "maximal.2d_periodic_near_2r|2 periodic 2.05 3.3 1 200 40 1"
  "maximal.2d_bounded_40x17.5|2 bounded 40 17.5 1 300 20 2"
  "maximal.3d_periodic_12x9x7.25|3 periodic 12 9 7.25 1 1 40 3"
  "maximal.3d_periodic_near_2r|3 periodic 2.1 2.5 3.2 1 200 40 1"
  "maximal.3d_bounded_12x9x7.25|3 bounded 12 9 7.25 1 300 20 2"
)
foreach(entry IN LISTS maximal_cases)
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 arguments)
  separate_arguments(arguments UNIX_COMMAND "${arguments}")
  if(PDSGEN_TEST_PYTHON)
    add_test(NAME ${name} COMMAND ${PDSGEN_TEST_PYTHON} ${check_maximal}
             $<TARGET_FILE:pdsgen_dump_points> ${arguments})
  else()
    # Registered anyway, so a missing SciPy shows up as a failure rather than a silent gap.
    add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} -E echo
             "no python3 with numpy and scipy found; set PDSGEN_TEST_PYTHON")
    set_tests_properties(${name} PROPERTIES WILL_FAIL TRUE)
  endif()
  set_tests_properties(${name} PROPERTIES LABELS unit)
endforeach()
# Wall-clock bounds hold on a loaded 2-core machine, not under a sanitizer's slowdown: a
# sanitized build compiles them out (PDSGEN_TIME_BOUNDS=0) and keeps every other check.
if(PDSGEN_SANITIZE)
  set(PDSGEN_TIME_BOUNDS 0)
else()
  set(PDSGEN_TIME_BOUNDS 1)
endif()
add_subdirectory(analyze)
add_subdirectory(masks)
# Reliability: the table of bad inputs, interrupted and failing runs, and the fuzz
# targets (built only with -DPDSGEN_FUZZ=ON and clang).
add_subdirectory(bad_inputs)
add_subdirectory(interrupts)
add_subdirectory(fuzz)
if(TARGET pdsgen_python)
  add_subdirectory(python)
endif()
