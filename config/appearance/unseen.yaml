# Looks never drawn in training (every range lies outside randomized.yaml's): evaluation flights
# under them show whether a policy depends on the training looks.
randomization:
  enabled: true
  material_gain: [1.25, 1.5]
  light_azimuth_deg: [0.0, 360.0]    # all directions are trained; the elevation is not
  light_elevation_deg: [5.0, 25.0]
  light_intensity: [0.85, 1.1]
  ambient: [0.1, 0.25]
  exposure: [0.55, 0.75]
  gamma: [1.25, 1.5]
  noise_std: [0.03, 0.05]
  blur_sigma_px: [1.0, 1.5]
