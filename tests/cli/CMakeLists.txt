# Bad input on the command line (issue #10): ldv-engine and ldv-bench run as a user would run them,
# from the repository root, with invalid arguments and missing or malformed files; each must exit
# non-zero with a message naming the place, never crash. Plus one short mission smoke run.
if(TARGET ldv-engine AND TARGET ldv-bench)
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  add_executable(ldv_cli_tests ${srcs})
  target_link_libraries(ldv_cli_tests PRIVATE ldv_options GTest::gtest GTest::gtest_main)
  target_compile_definitions(ldv_cli_tests PRIVATE
    LDV_ENGINE_EXE="$<TARGET_FILE:ldv-engine>" LDV_BENCH_EXE="$<TARGET_FILE:ldv-bench>")
  add_dependencies(ldv_cli_tests ldv-engine ldv-bench)
  gtest_discover_tests(ldv_cli_tests DISCOVERY_TIMEOUT 60
                       WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()
