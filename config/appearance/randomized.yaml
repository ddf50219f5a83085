# Domain randomisation for training: every episode draws its look from (seed, episode), uniformly
# within these ranges, so that a policy cannot rely on one colour, light or camera response.
randomization:
  enabled: true
  material_gain: [0.75, 1.25]        # per material and RGB channel: colours shift in hue and brightness
  light_azimuth_deg: [0.0, 360.0]
  light_elevation_deg: [25.0, 80.0]
  light_intensity: [0.35, 0.85]
  ambient: [0.25, 0.55]
  exposure: [0.75, 1.3]
  gamma: [0.8, 1.25]
  noise_std: [0.0, 0.03]
  blur_sigma_px: [0.0, 1.0]
