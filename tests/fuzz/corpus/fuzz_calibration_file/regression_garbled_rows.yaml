%YAML:1.0
---
format: ldv_rig_calibration
format_version: 1
source: unit test
created_utc: ""
devices:
   camera: ""
   ptu: ""
   ldv: ""
extrinsics:
   camera_r0: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 2.8222517412522234e-02, 1.0547414270687195e-02,
          9.9954601773160123e-01, 3.1490748917728927e-02,
          9.9943862423210350e-01, -1.1435432901334266e-02,
          -9.9910551106652423e-01, 3.1799189380279307e-02,
          2.7874528000608342e-02 ]
   camera_t_in_ldv_m:
      - 8.0520700592206162e-04
      - 1.2638037416421197e-02
      - 1.1677165884288550e+00
   ptu_r0: !!opencv-matrix
      rows:iiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiiii 3
      cols: 3
      dt: d
      data: [ 6.9592634367845962e-01, -1.9660751384637082e-03,
          -7.1811047807623618e-01, 1.0041386940699093e-02,
          9.9992512763711883e-01, 6.9935447520314466e-03,
          7.1804296161346626e-01, -1.2077817205166824e-02,
          6.9589398014993697e-01 ]
   ptu_t_in_ldv_m:
      - 9.7215457978806893e-04
      - 8.7661350509651891e-04
      - 1.4548438553605328e-01
   mirror_normal_in_ptu:
      - -5.0775865712006797e-04
      - -1.8339260581240108e-02
      - -9.9983169268756400e-01
   mirror_offset_in_ptu_m: 1.8394252986694011e-02
intrinsics:
   -
      zoom_position: 0
      fx_px: 938.
      fy_px: 9.3893799999999987e+02
      cx_px: 3.2150000000000000e+02
      cy_px: 238.
      k1: -8.0000000000000002e-02
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 0.
   -
      zoom_position: 2048
      fx_px: 1.4305244242185972e+03
      fy_px: 1.4319549486428157e+03
      cx_px: 3.2125000000000000e+02
      cy_px: 2.3818750000000000e+02
      k1: -7.0000000000000007e-02
      k2: 0.
      width_px: 640
 #    height_px: 480
      reprojection_rms_px: 0.
   -
      zoom_position: 4096
      fx_px: 2.1816632497718006e+03
      fy_px: 2.1838449130215722e+03
      cx_px: 321.
      cy_px: 2.3837500000000000e+02
      k1: -5.9999999999999998e-02
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 0.
   -
      zoom_position: 6144
      fx_px: 3.3272095567363313e+03
      fy_px: 3.3305367662930671e+03
      cx_px: 3.2075000000000000e+02
      cy_px: 2.3856250000000000e+02
      k1: -5.0000000000000003e-02
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 0.
   -
      zoom_position: 8192
      fx_px: 5.0742585665296956e+03
      fy_px: 5.0793328250962250e+03
      cx_px: 3.2050000000000000e+02
      cy_px: 2.3875000000000000e+02
      k1: -4.0000000000000001e-02
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 0.
   -
      zoom_position: 10240
      fx_px: 7.7386469234767337e+03
      fy_px: 7.7463855704002099e+03
      cx_px: 3.2025000000000000e+02
      cy_px: 2.3893750000000000e+02
      k1: -2.9999999999999999e-02
      k2: 0.
      width_px: 640062598619090e+04
      cx_px: 3.1975000000000000e+02
      cy_px: 2.3931250000000000e+02
      k1: -1.0000000000000000e-02
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 0.
   -
      zoom_position: 16384
      fx_px: 27450.
      fy_px: 2.7477449999999997e+04
      cx_px: 3.1950000000000000e+02
      cy_px: 2.3950000000000000e+02
      k1: 0.
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 0.
focus:
   a_per_step: -4.6999999999999997e-05
   b_ln_m: -1.4700000000000000e+00
   lens_focal_m: 2.0000000000000001e-01
   min_step: 0
   max_step: 3300
error_model:
   spot_pixel_error_px: 2.9999999999999999e-01
   ptu_resolution_rad: 2.2400000000000000e-04
notes: ""
