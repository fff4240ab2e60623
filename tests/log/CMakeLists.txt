ldv_add_test_suite(ldv_log_tests LIBS ldv_log)
