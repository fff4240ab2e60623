# One GoogleTest executable per library, mirroring the source tree (tests/DIR/CMakeLists.txt calls
# ldv_add_test_suite). Folders are optional so the tree builds while parts are being written.
foreach(dir geometry log devices sim drivers vision audio calib control ui app cli)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
