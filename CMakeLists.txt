cmake_minimum_required(VERSION 3.22)
project(ldv_workstation VERSION 0.1.0 LANGUAGES C CXX)

# Vision-aided laser Doppler vibrometry workstation. Layers, bottom to top (docs/architecture.md):
#   ldv_geometry -> ldv_devices -> ldv_sim / ldv_drivers -> ldv_vision / ldv_audio / ldv_calib
#   -> ldv_control (ldv_engine) -> ldv_ui -> executables in app/.
# Each library is its own target; a library only sees the headers of the targets it links, so a
# wrong include fails to compile. scripts/check-layers additionally rejects UI headers below ui/.

option(LDV_BUILD_GUI "Build the ImGui workstation (ldv-workstation, ldv_ui)" ON)
option(LDV_BUILD_TESTS "Build GoogleTest suites" ON)
option(LDV_WERROR "Treat warnings as errors" OFF)
option(LDV_ASAN "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(LDV_TSAN "Build with ThreadSanitizer" OFF)
option(LDV_FUZZ "Build libFuzzer targets (needs clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/LdvOptions.cmake)
include(cmake/LdvDependencies.cmake)

# Every library folder is optional so that the tree builds while parts are being written.
set(LDV_LIBRARY_DIRS
    engine/geometry
    engine/log
    devices/core
    devices/sim
    devices/drivers
    engine/vision
    engine/audio
    engine/calib
    engine/control)
foreach(dir IN LISTS LDV_LIBRARY_DIRS)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(LDV_BUILD_GUI AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/ui/CMakeLists.txt)
  add_subdirectory(ui)
endif()
add_subdirectory(app)

if(LDV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LDV_FUZZ AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tests/fuzz/CMakeLists.txt)
  add_subdirectory(tests/fuzz)
endif()
