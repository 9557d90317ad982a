# The Python module's tests (pytest), each file in a fresh interpreter that imports the module
# from the build tree, next to the real pdsgen executable for the comparisons.
set(python_tests arrays bad_arguments cli_equality density interrupts references)
foreach(name IN LISTS python_tests)
  add_test(NAME python.${name}
           COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${name}.py)
  set_tests_properties(python.${name} PROPERTIES LABELS python ENVIRONMENT
    "PYTHONPATH=$<TARGET_FILE_DIR:pdsgen_python>;PDSGEN_EXECUTABLE=$<TARGET_FILE:pdsgen>;PDSGEN_VERSION_HEADER=${PROJECT_BINARY_DIR}/include/pdsgen/version.h;PDSGEN_PROJECT_VERSION=${PROJECT_VERSION};PYTHONDONTWRITEBYTECODE=1")
endforeach()
# Timing-sensitive (a signal's latency): alone.
set_tests_properties(python.interrupts PROPERTIES RUN_SERIAL ON)
