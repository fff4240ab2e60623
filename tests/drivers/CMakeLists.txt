# Codecs byte for byte, transports, and every driver against its emulator over a pseudo-terminal
# and loopback TCP/UDP (127.0.0.1 only), with each injected fault; with the app's mission helper
# (ldv_sim_mission) also the whole mission through the emulated devices.
if(TARGET ldv_drivers)
  set(_drivers_test_libs ldv_drivers)
  if(TARGET ldv_sim)
    list(APPEND _drivers_test_libs ldv_sim)
  endif()
  if(TARGET ldv_sim_mission)
    list(APPEND _drivers_test_libs ldv_sim_mission)
  endif()
  ldv_add_test_suite(drivers_tests LIBS ${_drivers_test_libs})
endif()
