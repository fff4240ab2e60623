# ldv_calib: intrinsics per zoom (OpenCV), the joint extrinsic solve (Ceres, kept in one .cpp), the
# paper's four-step linear baseline, the focus curve, validation, calibration files, the wizard and
# the procedure that drives the wizard with the devices (laser spots by ldv_vision's detector).
ldv_add_library(ldv_calib PUBLIC ldv_geometry ldv_devices ldv_vision opencv_core opencv_calib3d
                PRIVATE Ceres::ceres opencv_imgproc)
