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
add_executable(ui_run_check gui/check_run.cpp)
target_link_libraries(ui_run_check PRIVATE ldv_options nlohmann_json::nlohmann_json)
if(TARGET ldv-workstation)
  # run_gui_test.sh exits 77 (skipped) when xvfb-run is missing.
  add_test(NAME ui_gui_operator_script
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_gui_test.sh $<TARGET_FILE:ldv-workstation>
                   $<TARGET_FILE:ui_screenshot_check> ${CMAKE_CURRENT_SOURCE_DIR}/operator_session.txt
                   ${CMAKE_BINARY_DIR}/ui-screenshots 260 --demo --lockstep
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(ui_gui_operator_script PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180)

  # Whole runs that must end normally (run_check.sh: exit 77 = skipped without xvfb-run), each
  # followed by ui_run_check on the statistics the run wrote.
  set(ui_run ${CMAKE_CURRENT_SOURCE_DIR}/run_check.sh $<TARGET_FILE:ldv-workstation>
             $<TARGET_FILE:ui_run_check>)
  set(ui_out ${CMAKE_BINARY_DIR}/ui-runs)
  # The layout persists: run 1 moves a window, run 2 finds it there.
  add_test(NAME ui_gui_layout_persists
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_layout_test.sh $<TARGET_FILE:ldv-workstation>
                   $<TARGET_FILE:ui_run_check> ${ui_out}/layout
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # The engine on the shipped emulated devices (real drivers over pty/UDP), a few seconds.
  add_test(NAME ui_gui_emulated_devices
           COMMAND ${ui_run} ${ui_out}/emulated 90 30 --devices assets/devices/emulated.json
                   --check --frames 90 --engine-contains assets/devices/emulated.json --snapshots
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # File errors: shown in the UI, no engine, no crash.
  add_test(NAME ui_gui_missing_scene
           COMMAND ${ui_run} ${ui_out}/missing_scene 20 0 --scene missing.json --check --frames 20
                   --no-engine --notice-contains missing.json
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  add_test(NAME ui_gui_bad_calibration
           COMMAND ${ui_run} ${ui_out}/bad_calibration 20 0 --calibration
                   tests/ui/bad_calibration.yaml --check --frames 20 --no-engine
                   --notice-contains bad_calibration.yaml
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # A device disconnect (the LDV's cable pulled 0.5 s after start-up, for 30 s) and a PTU timeout
  # while the engine runs: snapshots published after the faults began reach the UI, which shows the
  # devices' states and keeps running. (No snapshot-rate check: a PTU timing out on every call
  # slows the engine to about one snapshot per 2 s.)
  add_test(NAME ui_gui_device_faults
           COMMAND ${ui_run} ${ui_out}/device_faults 90 30 --fault ldv:disconnect:0.5:30 --fault
                   ptu:timeout:1:30 --check --frames 90 --engine-contains corridor --device-faults
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # A calibration wizard step on the real engine (the simulated lab in real time): three Accepts
  # of the intrinsics step, the simulator placing the board; the screenshot's snapshot shows them.
  add_test(NAME ui_gui_wizard_real_engine
           COMMAND ${ui_run} ${ui_out}/wizard 200 30 --scene assets/scenes/lab.json --script
                   ${CMAKE_CURRENT_SOURCE_DIR}/wizard_session.txt --check --engine-contains lab
                   --snapshots --wizard ${ui_out}/wizard/wizard_intrinsics.json intrinsics 0.1
                   "simulator placed the board"
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(ui_gui_layout_persists ui_gui_emulated_devices ui_gui_missing_scene
                       ui_gui_bad_calibration ui_gui_device_faults ui_gui_wizard_real_engine
                       PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
