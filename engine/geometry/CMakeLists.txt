# ldv_geometry: the paper's geometric and optical model (Sections III-IV). Pure math on Eigen,
# no devices and no I/O, so both the simulator (devices/sim) and the engine use the same model.
ldv_add_library(ldv_geometry PUBLIC Eigen3::Eigen)
