# A stereo depth camera as drones carry it: the Intel RealSense D435's depth stream at its
# 424 x 240 mode, 87 degrees horizontal field of view (about 56 degrees vertical), through the
# depth camera model of src/sim/depth_sensor.h. camera/depth/image_raw is then 16UC1 millimetres
# with 0 = no data, as the realsense2_camera driver publishes it; ground_truth/depth/image_raw keeps
# the true 32FC1 depth for the reward. (The RGB image is rendered with the depth's view; a depth
# policy does not use it.)
sim:
  camera: {width_px: 424, height_px: 240, hfov_deg: 87.0, max_range_m: 30.0, supersample: 1}
  depth_sensor:
    enabled: true
    min_range_m: 0.11        # the D435's minimum Z at 424 x 240
    max_range_m: 10.0        # farther: no data
    # Stereo error grows with z^2: RMS = z^2 * subpixel / (focal_px * baseline) (Intel's
    # formula); at 424 px, 50 mm baseline and 0.08 subpixel that is 0.007 m at 1 m. Nominal: 2 %
    # at 2.5 m. Evaluation flies the nominal values; training draws each episode's within ranges.
    noise_per_m2: 0.008
    edge_jump: 0.1           # a relative jump to a neighbour this large is a depth edge ...
    edge_dropout: 0.7        # ... whose pixels have no data with this probability
    surface_dropout: 0.05    # share of the world's surface patches that return nothing
    surface_patch_m: 0.4
    ranges:                  # per-episode draws in training (train.launch: randomize_sensor)
      noise_per_m2: [0.004, 0.016]
      edge_dropout: [0.4, 1.0]
      surface_dropout: [0.0, 0.12]
