# Installs the build tree into a scratch prefix, then configures, builds and runs the consumer
# project in tests/consumer against it: proof that find_package(pdsgen) works from an install.
# Arguments: BUILD_DIR, SOURCE_DIR (tests/consumer), WORK_DIR (scratch), GENERATOR, CXX_COMPILER
# (pdsgen's own: a sanitizer build's pdsgen::core needs the same compiler's sanitizer runtime,
# whose link flags the exported pdsgen_flags carries), and, when the Python module is built,
# PYTHON (its interpreter) and PYTHON_SITE (its site directory under the prefix).
file(REMOVE_RECURSE "${WORK_DIR}")

function(step)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE result)
  if(NOT result EQUAL 0)
    list(JOIN ARGV " " command)
    message(FATAL_ERROR "failed (${result}): ${command}")
  endif()
endfunction()

step(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
foreach(installed bin/pdsgen bin/pdsanalyze lib/pdsgen/pdsgen_image.so include/pdsgen/sampler.h
                  include/pdsgen/version.h
                  share/man/man1/pdsgen.1 share/man/man1/pdsanalyze.1
                  share/doc/pdsgen/LICENSE)
  if(NOT EXISTS "${WORK_DIR}/prefix/${installed}")
    message(FATAL_ERROR "not installed: ${installed}")
  endif()
endforeach()
# The installed API is exactly these headers; everything else is internal.
file(GLOB_RECURSE headers RELATIVE "${WORK_DIR}/prefix/include" "${WORK_DIR}/prefix/include/*")
list(SORT headers)
if(NOT headers STREQUAL "pdsgen/error.h;pdsgen/mask.h;pdsgen/sampler.h;pdsgen/version.h")
  message(FATAL_ERROR "installed headers: ${headers}")
endif()
step(${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build" -G "${GENERATOR}"
     "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
step(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
# One version: the installed header's (printed by the consumer) is the executable's.
execute_process(COMMAND "${WORK_DIR}/build/pdsgen_consumer" RESULT_VARIABLE result
                OUTPUT_VARIABLE consumer_out)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "the consumer failed (${result}): ${consumer_out}")
endif()
execute_process(COMMAND "${WORK_DIR}/prefix/bin/pdsgen" --version RESULT_VARIABLE result
                OUTPUT_VARIABLE version_out)
string(REGEX MATCH "version ([0-9.]+)" header_version "${consumer_out}")
set(header_version "${CMAKE_MATCH_1}")
if(NOT result EQUAL 0 OR NOT version_out STREQUAL "pdsgen ${header_version}\n")
  message(FATAL_ERROR "pdsgen --version says '${version_out}', version.h '${header_version}'")
endif()

# The installed pdsgen finds its image module relative to itself.
step("${WORK_DIR}/prefix/bin/pdsgen" --tile 16 --radius 2 -o "${WORK_DIR}/mask.png")
if(NOT EXISTS "${WORK_DIR}/mask.png")
  message(FATAL_ERROR "the installed pdsgen wrote no mask.png")
endif()

# The Python module: installed into the site directory, importable by a fresh interpreter that
# looks there, with the same version.
if(PYTHON)
  execute_process(COMMAND ${CMAKE_COMMAND} -E env "PYTHONPATH=${WORK_DIR}/prefix/${PYTHON_SITE}"
                          ${PYTHON} -c "import pdsgen; print(pdsgen.__file__, pdsgen.__version__, sep='\\n')"
                  RESULT_VARIABLE result OUTPUT_VARIABLE python_out ERROR_VARIABLE python_err)
  string(FIND "${python_out}" "${WORK_DIR}/prefix/${PYTHON_SITE}/pdsgen." from_prefix)
  string(FIND "${python_out}" ".so\n${header_version}\n" version_at)
  if(NOT result EQUAL 0 OR NOT from_prefix EQUAL 0 OR version_at LESS 0)
    message(FATAL_ERROR "the installed Python module: '${python_out}' ${python_err}")
  endif()
endif()
