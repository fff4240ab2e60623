# ldv_ui tests: unit tests of the UI's pure parts (view mapping, script parsing, frame statistics,
# actions), and the GUI test: ldv-workstation under xvfb-run plays an operator script, saves
# screenshots, and ui_screenshot_check compares their pixels with where the engine said things were.
if(NOT TARGET ldv_ui)
  return()
endif()
ldv_add_test_suite(ldv_ui_tests LIBS ldv_ui)

add_executable(ui_screenshot_check gui/check_screenshots.cpp)
target_link_libraries(ui_screenshot_check PRIVATE ldv_options ldv_ui opencv_imgcodecs
                                                  nlohmann_json::nlohmann_json)
if(TARGET ldv-workstation)
  # run_gui_test.sh exits 77 (skipped) when xvfb-run is missing.
  add_test(NAME ui_gui_operator_script
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_gui_test.sh $<TARGET_FILE:ldv-workstation>
                   $<TARGET_FILE:ui_screenshot_check> ${CMAKE_CURRENT_SOURCE_DIR}/operator_session.txt
                   ${CMAKE_BINARY_DIR}/ui-screenshots 260 --demo --lockstep
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(ui_gui_operator_script PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)
endif()
