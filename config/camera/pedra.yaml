# PEDRA's camera: 320 x 180 at 80 degrees horizontal field of view.
sim:
  camera: {width_px: 320, height_px: 180, hfov_deg: 80.0, max_range_m: 30.0}
reward:
  window_width_px: 160
  window_height_px: 90
