# ldv_calib: intrinsics per zoom (OpenCV), the joint extrinsic solve (Ceres, kept in one .cpp), the
# paper's four-step linear baseline, the focus curve, validation, calibration files and the wizard.
# The laser spot detector is injected (a std::function), so ldv_vision is not a link dependency.
ldv_add_library(ldv_calib PUBLIC ldv_geometry ldv_devices opencv_core opencv_calib3d PRIVATE
                Ceres::ceres opencv_imgproc)
