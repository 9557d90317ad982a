# pdsanalyze's tests: known answers for the metrics (Catch2, one CTest test per case, all named
# analyze.*) and CLI checks. Built only with the tools (the tool is what they test).
if(TARGET pdsanalyze_cli)
  find_package(Catch2 REQUIRED)
  include(Catch)
  add_executable(pdsanalyze_tests
    catch_main.cpp
    test_fft.cpp
    test_mask.cpp
    test_layouts.cpp
    test_points.cpp
    test_readers_cli.cpp
  )
  target_link_libraries(pdsanalyze_tests PRIVATE pdsanalyze_cli pdsgen::core_internal Catch2::Catch2
                                                 nlohmann_json::nlohmann_json pdsgen_flags)
  target_include_directories(pdsanalyze_tests PRIVATE ${PROJECT_SOURCE_DIR}/tests)  # helpers/
  target_compile_definitions(pdsanalyze_tests PRIVATE PDSGEN_TIME_BOUNDS=${PDSGEN_TIME_BOUNDS})
  catch_discover_tests(pdsanalyze_tests TEST_PREFIX "analyze." PROPERTIES LABELS analyze)

  # The installed binary itself: --version, and every long option of --help documented in the
  # man page.
  add_test(NAME analyze.cli.version COMMAND pdsanalyze --version)
  set_tests_properties(analyze.cli.version PROPERTIES PASS_REGULAR_EXPRESSION
                       "^pdsanalyze ${PROJECT_VERSION}" LABELS analyze)
  add_test(NAME analyze.man_page_lists_every_option
           COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:pdsanalyze>
                   -DMAN=${PROJECT_SOURCE_DIR}/man/pdsanalyze.1
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/check_man_page.cmake)
  set_tests_properties(analyze.man_page_lists_every_option PROPERTIES LABELS analyze)

  # Channel 0 of a multi-channel PNG, as pdsgen writes it, measures as the one-channel mask.
  if(TARGET pdsgen)
    add_test(NAME analyze.mask_channel0_as_stored
             COMMAND ${CMAKE_COMMAND} -DPDSGEN=$<TARGET_FILE:pdsgen>
                     -DPDSANALYZE=$<TARGET_FILE:pdsanalyze> -DWORK=${CMAKE_CURRENT_BINARY_DIR}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_mask_channel0.cmake)
    set_tests_properties(analyze.mask_channel0_as_stored PROPERTIES LABELS analyze)
    # A corrupt PNG: one line on stderr (libpng's own is captured), exit 1.
    add_test(NAME analyze.corrupt_png_one_line
             COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/check_png_errors.sh $<TARGET_FILE:pdsgen>
                     $<TARGET_FILE:pdsanalyze>)
    set_tests_properties(analyze.corrupt_png_one_line PROPERTIES LABELS analyze)
    add_test(NAME analyze.points_golden_reports
             COMMAND ${CMAKE_COMMAND} -DPDSGEN=$<TARGET_FILE:pdsgen>
                     -DPDSANALYZE=$<TARGET_FILE:pdsanalyze> -DWORK=${CMAKE_CURRENT_BINARY_DIR}
                     -DGOLDEN=${CMAKE_CURRENT_SOURCE_DIR}/golden
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_golden_points.cmake)
    set_tests_properties(analyze.points_golden_reports PROPERTIES LABELS analyze)
  endif()
endif()
