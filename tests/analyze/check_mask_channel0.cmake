# pdsanalyze --mask reads channel 0 of a multi-channel mask as stored: the report of a 2- or
# 4-channel PNG (uint8 and uint16) equals that of the one-channel PNG of the same seed. A reader
# that took the last channel for alpha and multiplied by it would change every figure.
foreach(type uint8 uint16)
  set(reports "")
  foreach(channels 1 2 4)
    set(png ${WORK}/channel0_${type}_${channels}.png)
    execute_process(COMMAND ${PDSGEN} --tile 64 --mask threshold --type ${type} --channels
                            ${channels} -o ${png} RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "pdsgen failed (${rc}) for ${channels} channels ${type}")
    endif()
    execute_process(COMMAND ${PDSANALYZE} ${png} --mask --json OUTPUT_VARIABLE report
                    RESULT_VARIABLE rc)
    if(NOT rc EQUAL 0)
      message(FATAL_ERROR "pdsanalyze failed (${rc}) on ${png}")
    endif()
    # The report names its input file; compare the rest.
    string(REPLACE "${png}" "" report "${report}")
    if(channels EQUAL 1)
      set(one "${report}")
    elseif(NOT report STREQUAL one)
      message(FATAL_ERROR "${type}: the ${channels}-channel report differs from the one-channel "
                          "one:\n${report}\n---\n${one}")
    endif()
  endforeach()
endforeach()
message(STATUS "channel 0 of 2- and 4-channel PNGs reads as the one-channel mask")
