# pdsgen_find_test_python(VAR IMPORTS DOC): sets the cache variable VAR to the first Python 3
# interpreter that can run `import IMPORTS`, unless VAR is already set. A pyenv or virtualenv
# python3 on PATH often lacks Debian's modules while /usr/bin/python3 has them, so both are tried.
function(pdsgen_find_test_python var imports doc)
  if(${var})
    return()
  endif()
  find_package(Python3 COMPONENTS Interpreter QUIET)
  foreach(candidate IN ITEMS "${Python3_EXECUTABLE}" /usr/bin/python3)
    if(candidate)
      execute_process(COMMAND "${candidate}" -c "import ${imports}"
                      RESULT_VARIABLE import_failed OUTPUT_QUIET ERROR_QUIET)
      if(NOT import_failed)
        set(${var} "${candidate}" CACHE FILEPATH "${doc}")
        return()
      endif()
    endif()
  endforeach()
endfunction()
