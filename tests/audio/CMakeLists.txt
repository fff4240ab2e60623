if(TARGET ldv_audio)
  ldv_add_test_suite(ldv_audio_tests LIBS ldv_audio PkgConfig::SNDFILE)
endif()
