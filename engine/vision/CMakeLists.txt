# ldv_vision: the image-processing parts of the paper (Sections V.A and V.C): laser spot detection
# (the paper's flood-fill detector and a laser-on/laser-off difference detector), mean-shift colour
# segmentation (OpenCV baseline and a faster one) with surface candidates, and moving-target
# detection. Plain synchronous functions on images; no threads, no devices.
ldv_add_library(ldv_vision PUBLIC ldv_devices ldv_geometry opencv_core opencv_imgproc opencv_video
                opencv_objdetect)
