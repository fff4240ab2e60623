# ldv_devices: what the engine may know about hardware - device interfaces, statuses, the shared
# clock and the device set. Simulated devices (devices/sim) and real drivers (devices/drivers)
# implement these interfaces.
ldv_add_library(ldv_devices PUBLIC ldv_geometry opencv_core Threads::Threads)
