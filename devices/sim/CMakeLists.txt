# ldv_sim: the simulated world (scene files, ray casting, PTZ rendering), the simulated devices
# (PTZ camera, PTU + mirror by SIM-WORLD; LDV and velocity output by SIM-LDV) and the truth API
# that only tests and benchmarks may use.
ldv_add_library(ldv_sim PUBLIC ldv_devices ldv_geometry opencv_core opencv_imgproc opencv_imgcodecs
                nlohmann_json::nlohmann_json PRIVATE PkgConfig::SNDFILE)
# Scene names and speech files resolve against the source tree unless LDV_SOURCE_DIR says otherwise.
target_compile_definitions(ldv_sim PRIVATE LDV_SIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
