# Installs the build tree into a scratch prefix, then configures, builds and runs the consumer
# project in tests/consumer against it: proof that find_package(pdsgen) works from an install.
# Arguments: BUILD_DIR, SOURCE_DIR (tests/consumer), WORK_DIR (scratch), GENERATOR, CXX_COMPILER
# (pdsgen's own: a sanitizer build's pdsgen::core needs the same compiler's sanitizer runtime,
# whose link flags the exported pdsgen_flags carries).
file(REMOVE_RECURSE "${WORK_DIR}")

function(step)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE result)
  if(NOT result EQUAL 0)
    list(JOIN ARGV " " command)
    message(FATAL_ERROR "failed (${result}): ${command}")
  endif()
endfunction()

step(${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix")
foreach(installed bin/pdsgen include/pdsgen/sampler.h share/man/man1/pdsgen.1
                  share/doc/pdsgen/LICENSE)
  if(NOT EXISTS "${WORK_DIR}/prefix/${installed}")
    message(FATAL_ERROR "not installed: ${installed}")
  endif()
endforeach()
step(${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${WORK_DIR}/build" -G "${GENERATOR}"
     "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
step(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
step("${WORK_DIR}/build/pdsgen_consumer")
step("${WORK_DIR}/prefix/bin/pdsgen" --version)
