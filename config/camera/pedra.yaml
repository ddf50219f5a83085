# The paper's camera, through PEDRA: 320 x 180 at 80 degrees horizontal field of view. The actor
# resizes the RGB image to the network's 103 x 103; the reward uses the full 320 x 180 depth (its
# central window is a fraction of the image, config/reward.yaml).
sim:
  camera: {width_px: 320, height_px: 180, hfov_deg: 80.0, max_range_m: 30.0, supersample: 1}
