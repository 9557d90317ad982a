# pdsanalyze's report of pdsgen point sets is byte for byte the recorded one (golden/points_*):
# the neighbour searches may change how they find points, never what they report. The golden
# files were written by the grid-based searches these replaced, except the two 3D ones (g3,
# rect3): the 3D sampler's corner split (src/core/SAMPLER.md, "Covers") changed those sets, and
# their reports were recorded again, each count, minimum distance, coverage and empty ball
# checked against SciPy's periodic k-d tree and a probe grid.
cmake_policy(SET CMP0007 NEW)  # keep the empty field of a case without options
set(cases
    "g2f|--tile 512 --radius 4 --seed 3|ply|--json"
    "g2d|--tile 300 --radius 2 --seed 5 --type double|ply|"
    "g3|--tile 40 --radius 3 --dim 3 --seed 7|csv|--tile 40 --json"
    "small|--tile 16 --radius 3 --seed 9|csv|--tile 16 --json"
    "rect|--tile 64x32 --radius 2 --seed 2|csv|--tile 64x32 --json"
    "rect3|--tile 30x20x10 --radius 2 --seed 4|csv|--tile 30x20x10 --json")
foreach(entry ${cases})
  string(REPLACE "|" ";" parts "${entry}")
  list(GET parts 0 name)
  list(GET parts 1 generate)
  list(GET parts 2 ext)
  list(GET parts 3 analyze)
  separate_arguments(generate UNIX_COMMAND "${generate}")
  separate_arguments(analyze UNIX_COMMAND "${analyze}")
  set(points ${WORK}/golden_${name}.${ext})
  execute_process(COMMAND ${PDSGEN} ${generate} -o ${points} RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pdsgen failed (${rc}) for ${name}")
  endif()
  execute_process(COMMAND ${PDSANALYZE} ${points} ${analyze} OUTPUT_VARIABLE report
                  RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pdsanalyze failed (${rc}) on ${points}")
  endif()
  file(GLOB golden ${GOLDEN}/points_${name}.*)
  file(READ ${golden} expected)
  if(NOT report STREQUAL expected)
    message(FATAL_ERROR "${name}: the report differs from ${golden}:\n${report}")
  endif()
endforeach()
message(STATUS "every report equals its golden file")
