if(TARGET ldv_calib)
  ldv_add_test_suite(ldv_calib_tests LIBS ldv_calib opencv_imgproc opencv_calib3d)
endif()
