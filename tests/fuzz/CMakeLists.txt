# libFuzzer targets (issue #10): every protocol decoder and every file loader. Built only with
# -DLDV_FUZZ=ON and clang (scripts/fuzz does both in build-fuzz/); the libraries in that build are
# instrumented through ldv_options (see cmake/LdvOptions.cmake).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "LDV_FUZZ needs clang; fuzz targets skipped")
  return()
endif()
add_custom_target(fuzz_all)
function(ldv_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  foreach(lib IN LISTS ARG_LIBS)
    if(NOT TARGET ${lib})
      return()
    endif()
  endforeach()
  add_executable(${name} ${name}.cpp ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ldv_options ${ARG_LIBS})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  add_dependencies(fuzz_all ${name})
endfunction()

ldv_add_fuzzer(fuzz_ptu_codec LIBS ldv_drivers)
ldv_add_fuzzer(fuzz_visca_codec LIBS ldv_drivers)
ldv_add_fuzzer(fuzz_polytec_codec LIBS ldv_drivers)
ldv_add_fuzzer(fuzz_device_config LIBS ldv_drivers)
ldv_add_fuzzer(fuzz_scene LIBS ldv_sim)
ldv_add_fuzzer(fuzz_session_log LIBS ldv_log)
# The calibration loader alone, without the Ceres solvers of ldv_calib.
if(EXISTS ${PROJECT_SOURCE_DIR}/engine/calib/src/calibration_file.cpp)
  ldv_add_fuzzer(fuzz_calibration_file
                 SOURCES ${PROJECT_SOURCE_DIR}/engine/calib/src/calibration_file.cpp
                 LIBS ldv_geometry ldv_devices opencv_core)
  if(TARGET fuzz_calibration_file)
    target_include_directories(fuzz_calibration_file PRIVATE ${PROJECT_SOURCE_DIR}/engine/calib/include)
  endif()
endif()
