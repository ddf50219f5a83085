# Simulator defaults. Loaded into the sim node's private namespace; the action grid is a preset of
# its own (config/actions, sim.launch's actions:=, PEDRA's by default).
body_radius_m: 0.2          # collision sphere of the drone
step_duration_s: 0.1        # sim time per lock-step
camera_offset_m: [0.1, 0.0, 0.0]   # camera_link in base_link (inside the body sphere)
start_min_view_m: 2.0       # a start must see this far ahead (the reward's central view), else refused / drawn again
# A set of worlds (world:="corridor:0-999 long_corridor ..."): episodes fly in blocks of
# sim.launch's world_block_episodes draws per world (20; evaluate.launch: 1), the next block's
# world built in the background meanwhile (docs/simulator.md).
world_cache: 4              # built worlds kept (24-74 MB each, docs/simulator.md)
markers_max_mb: 8.0         # world/markers' latched size at most; a larger world is drawn as coarser cubes
# How the room is lit and how the camera exposes it (src/sim/appearance.h). No term depends on the
# distance to the camera or the viewing angle: "dark = far" is not something a real room teaches.
appearance:
  light_azimuth_deg: 35.0     # key light, counter-clockwise from +x; a fill light (0.35 of it) opposite
  light_elevation_deg: 60.0
  light_intensity: 0.5        # diffuse; the baked ambient occlusion darkens corners on top
  ambient: 0.42
  exposure: 1.0               # linear gain
  gamma: 1.0
  noise_std: 0.0              # Gaussian pixel noise, fraction of full scale
  blur_sigma_px: 0.0
# Domain randomisation: config/appearance/*.yaml (fixed, randomized for training, unseen for
# evaluation under looks never trained on).
