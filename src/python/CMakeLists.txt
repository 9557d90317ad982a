# The Python module `pdsgen` (pybind11 against NumPy's runtime API): sample(), mask() and
# rasterize() over pdsgen::core, installed into the interpreter's site directory under the
# install prefix. Built by default when pybind11 and the interpreter's headers are found and
# the build is not sanitized; -DPDSGEN_BUILD_PYTHON=OFF turns it off.
#
# The interpreter: -DPython_EXECUTABLE=..., else Debian's /usr/bin/python3 where it exists (the
# one python3-numpy and python3-pybind11 install for; a python3 earlier on PATH, such as a
# pyenv one, may lack NumPy).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter of the module")
endif()
find_package(Python 3.9 COMPONENTS Interpreter Development.Module QUIET)
if(Python_FOUND)
  set(PYBIND11_FINDPYTHON ON)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
# Not with sanitizers: an instrumented module cannot be imported by an uninstrumented python3.
if(pybind11_FOUND AND NOT PDSGEN_SANITIZE)
  set(python_default ON)
else()
  set(python_default OFF)
endif()
option(PDSGEN_BUILD_PYTHON "Build the Python module (needs pybind11 and Python's headers)"
       ${python_default})
if(NOT PDSGEN_BUILD_PYTHON)
  message(STATUS "pdsgen: the Python module is not built (PDSGEN_BUILD_PYTHON is OFF)")
  return()
endif()
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "PDSGEN_BUILD_PYTHON needs pybind11 and Python's headers "
                      "(apt-get install pybind11-dev python3-pybind11 python3-dev)")
endif()

# The site directory relative to the prefix, as the interpreter's own scheme names it
# (Debian: lib/python3.11/dist-packages, which /usr/local's python3 has on sys.path).
if(NOT DEFINED PDSGEN_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python_EXECUTABLE} -c
            "import sysconfig; p = sysconfig.get_path('platlib', vars={'base': '/@', 'platbase': '/@'}); print(p.split('/@/', 1)[1].removeprefix('local/'))"
    OUTPUT_VARIABLE site_dir OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE site_result)
  if(NOT site_result EQUAL 0 OR site_dir STREQUAL "")
    set(site_dir lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages)
  endif()
  set(PDSGEN_PYTHON_INSTALL_DIR ${site_dir} CACHE STRING
      "Where the Python module is installed, relative to the prefix")
endif()

pybind11_add_module(pdsgen_python MODULE
  arguments.cpp
  long_call.cpp
  module.cpp
  pixels.cpp
  spacing.cpp
)
set_target_properties(pdsgen_python PROPERTIES OUTPUT_NAME pdsgen)
# pybind11 links the module with -flto, whose link step g++ then runs serially with a warning.
# With -flto=auto on the same link line (CMake puts it before pybind11's -flto; g++ keeps its
# job count) the step uses the machine's cores, without the warning.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  target_link_options(pdsgen_python PRIVATE -flto=auto)
endif()
target_link_libraries(pdsgen_python PRIVATE pdsgen::core_internal pdsgen_cli_lib pdsgen_flags)
# The static libraries it links go into a shared object.
foreach(library pdsgen_core pdsgen_io pdsgen_cli_lib pdsgen_interrupt)
  set_target_properties(${library} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endforeach()
install(TARGETS pdsgen_python LIBRARY DESTINATION ${PDSGEN_PYTHON_INSTALL_DIR})
