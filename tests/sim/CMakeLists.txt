if(TARGET ldv_sim)
  ldv_add_test_suite(ldv_sim_tests LIBS ldv_sim)
endif()
