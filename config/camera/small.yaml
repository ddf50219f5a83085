# Small camera for fast training: rendered directly at the network's input size.
sim:
  camera: {width_px: 103, height_px: 103, hfov_deg: 80.0, max_range_m: 30.0}
reward:
  window_width_px: 51
  window_height_px: 51
