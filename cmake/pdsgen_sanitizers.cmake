# Sanitizer and fuzzing builds, through the pdsgen_flags interface target so that
# every pdsgen target gets them and nothing else does:
#   -DPDSGEN_SANITIZE=ON  AddressSanitizer and UndefinedBehaviorSanitizer, any report fatal
#                         (GCC or Clang). The link flags travel with the exported pdsgen_flags,
#                         so a project linking an installed sanitized pdsgen::core links the
#                         runtime too.
#   -DPDSGEN_SANITIZE_THREAD=ON  ThreadSanitizer instead (.ci/run builds only the thread tests).
#   -DPDSGEN_FUZZ=ON      the libFuzzer targets of tests/fuzz (Clang only; with
#                         PDSGEN_SANITIZE=ON, whose runtime provides the coverage callbacks).
option(PDSGEN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(PDSGEN_SANITIZE_THREAD "Build with ThreadSanitizer (not with PDSGEN_SANITIZE)" OFF)
option(PDSGEN_FUZZ "Build the libFuzzer targets in tests/fuzz (Clang, with PDSGEN_SANITIZE)" OFF)

if(PDSGEN_SANITIZE)
  set(pdsgen_sanitizer_flags -fsanitize=address,undefined -fno-sanitize-recover=all
      -fno-omit-frame-pointer)
  target_compile_options(pdsgen_flags INTERFACE ${pdsgen_sanitizer_flags})
  target_link_options(pdsgen_flags INTERFACE ${pdsgen_sanitizer_flags})
endif()
if(PDSGEN_SANITIZE_THREAD)
  if(PDSGEN_SANITIZE)
    message(FATAL_ERROR "PDSGEN_SANITIZE_THREAD and PDSGEN_SANITIZE exclude each other")
  endif()
  set(pdsgen_sanitizer_flags -fsanitize=thread -fno-omit-frame-pointer)
  target_compile_options(pdsgen_flags INTERFACE ${pdsgen_sanitizer_flags})
  target_link_options(pdsgen_flags INTERFACE ${pdsgen_sanitizer_flags})
endif()
if(PDSGEN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PDSGEN_FUZZ needs Clang (libFuzzer): configure with "
                        "-DCMAKE_CXX_COMPILER=clang++")
  endif()
  if(NOT PDSGEN_SANITIZE)
    message(FATAL_ERROR "PDSGEN_FUZZ needs PDSGEN_SANITIZE=ON")
  endif()
  if(NOT PDSGEN_BUILD_TESTS OR NOT PDSGEN_BUILD_TOOLS)
    message(FATAL_ERROR "PDSGEN_FUZZ needs PDSGEN_BUILD_TESTS and PDSGEN_BUILD_TOOLS")
  endif()
endif()
