# A fast option: rendered directly at the network's input size, 103 x 103 at 80 x 80 degrees (a
# taller view than the paper's 80 x 47: the same reward window fraction covers more of the floor
# and ceiling).
sim:
  camera: {width_px: 103, height_px: 103, hfov_deg: 80.0, max_range_m: 30.0, supersample: 1}
