# ldv_drivers: transports (serial, TCP, UDP, pipe), protocol codecs (PTU ASCII, VISCA, Polytec),
# the real drivers behind the devices/core interfaces, the protocol emulators, the device
# configuration and the device-set factory. The emulators run on top of any devices/core
# implementation; the factory's default simulator hook (src/sim_hook.cpp) uses ldv_sim when this
# build has it, which is the only use of ldv_sim here (docs/architecture.md).
set(_drivers_private nlohmann_json::nlohmann_json opencv_videoio opencv_imgproc Threads::Threads)
if(TARGET ldv_sim)
  list(APPEND _drivers_private ldv_sim)
endif()
ldv_add_library(ldv_drivers PUBLIC ldv_devices PRIVATE ${_drivers_private})
