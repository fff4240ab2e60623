%YAML:1.0
---
format: ldv_rig_calibration
format_version: 1
source: wizard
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
      data: [ -2.0878917117615581e-02, -1.5875320201830443e-02,
          9.9965596333362872e-01, -1.6677138554489181e-02,
          9.9974033814558250e-01, 1.5528339711337770e-02,
          -9.9964290817753032e-01, -1.6347186089529085e-02,
          -2.1138250573881301e-02 ]
   camera_t_in_ldv_m:
      - 1.1381686699613529e-02
      - -1.8671474382731192e-03
      - 1.1593601861683784e+00
   ptu_r0: !!opencv-matrix
      rows: 3
      cols: 3
      dt: d
      data: [ 7.1281899121600145e-01, -1.0687208100971786e-05,
          -7.0134804886560120e-01, 1.8557622378381736e-03,
          9.9999652797829219e-01, 1.8708762324784727e-03,
          7.0134559377550709e-01, -2.6351313333915632e-03,
          7.1281653612590756e-01 ]
   ptu_t_in_ldv_m:
      - 1.0026400785492213e-03
      - -7.6918694677841938e-03
      - 1.3953721962583629e-01
   mirror_normal_in_ptu:
      - 9.5408504569579656e-04
      - -5.3971060075061533e-03
      - -9.9998498037144012e-01
   mirror_offset_in_ptu_m: 2.0615005173747179e-02
intrinsics:
   -
      zoom_position: 0
      fx_px: 9.3677808861799724e+02
      fy_px: 9.3774127422334413e+02
      cx_px: 3.2125577352937330e+02
      cy_px: 2.3806606292406556e+02
      k1: -7.8778652832056623e-02
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 1.3267451631686719e-01
   -
      zoom_position: 1024
      fx_px: 1.1566501569708853e+03
      fy_px: 1.1580836407620418e+03
      cx_px: 3.2125577352937330e+02
      cy_px: 2.3806606292406556e+02
      k1: -6.7708646390126637e-02
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 1.3414144471088421e-01
   -
      zoom_position: 2048
      fx_px: 1.4322374998884320e+03
      fy_px: 1.4342208905601433e+03
      cx_px: 3.2125577352937330e+02
      cy_px: 2.3806606292406556e+02
      k1: -7.4379287184313553e-02
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 1.3962263854138726e-01
   -
      zoom_position: 3072
      fx_px: 1.7686987171758458e+03
      fy_px: 1.7690718148574442e+03
      cx_px: 3.2125577352937330e+02
      cy_px: 2.3806606292406556e+02
      k1: -7.1253915579301302e-02
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 1.4005962639572039e-01
   -
      zoom_position: 4096
      fx_px: 2.1900066788429444e+03
      fy_px: 2.1902292949021703e+03
      cx_px: 3.2125577352937330e+02
      cy_px: 2.3806606292406556e+02
      k1: -5.1077454764278982e-02
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 1.3555408087314602e-01
   -
      zoom_position: 5120
      fx_px: 2.6882011804952926e+03
      fy_px: 2.6875393571989948e+03
      cx_px: 3.2125577352937330e+02
      cy_px: 2.3806606292406556e+02
      k1: -4.3515366975762221e-02
      k2: 0.
      width_px: 640
      height_px: 480
      reprojection_rms_px: 1.4015475026954782e-01
focus:
   a_per_step: -4.7237000441247701e-05
   b_ln_m: -1.4684353288177994e+00
   lens_focal_m: 2.0000000000000001e-01
   min_step: 0
   max_step: 3300
error_model:
   spot_pixel_error_px: 2.9999999999999999e-01
   ptu_resolution_rad: 2.2439698192891095e-04
notes: "plane fit: mean distance 4.62 mm over 36 points"
