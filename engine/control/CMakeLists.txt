# ldv_control: pointing, focusing, hypothesis-and-test, the safety interlock, the mission and the
# engine thread. Vision, audio and calibration are optional while they are being written: each is
# linked (and its adapter compiled in, via __has_include) only if its target exists.
set(LDV_CONTROL_OPTIONAL)
foreach(lib ldv_vision ldv_audio ldv_calib)
  if(TARGET ${lib})
    list(APPEND LDV_CONTROL_OPTIONAL ${lib})
  endif()
endforeach()
ldv_add_library(ldv_control PUBLIC ldv_devices ldv_geometry opencv_core opencv_imgproc Threads::Threads
                ${LDV_CONTROL_OPTIONAL} PRIVATE nlohmann_json::nlohmann_json)
