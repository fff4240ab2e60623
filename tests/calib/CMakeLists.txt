if(TARGET ldv_calib)
  set(ldv_calib_test_libs ldv_calib opencv_imgproc opencv_calib3d)
  # The simulator runs the whole procedure in the tests (truth compared there only).
  if(TARGET ldv_sim)
    list(APPEND ldv_calib_test_libs ldv_sim)
  endif()
  ldv_add_test_suite(ldv_calib_tests LIBS ${ldv_calib_test_libs})
endif()
