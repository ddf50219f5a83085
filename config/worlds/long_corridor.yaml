# Long Corridor: a long, simple corridor with two turns, three doorways, pillars and side
# obstacles; 2.6 m wide, 3 m high, about 80 m of centre line from the start to the far end.
# Frame: REP 103 (x forward along the first segment, y left, z up), metres, floor at z = 0.
#
# The default start is the paper's pose (994, 95, 220) cm, yaw 21 deg, given in Unreal Engine's
# left-handed frame (x forward, y right, z up, centimetres). In this right-handed frame that is
# x = 9.94 m, y = -0.95 m, z = 2.2 m, yaw = -21 deg (y and yaw change sign).
name: long_corridor
resolution_m: 0.1
bounds: {min: [-0.2, -2.4, -0.2], max: [70.2, 22.2, 3.2]}
# reach_m: how far a flight from the start can get before the corridor ends: the centre line to the
# east end wall, less 2 m there (the reward's crash distance, 0.07 x 20 m = 1.4 m, and a margin)
# and 2.5 m for each corner still ahead (a flight cuts corners). A validation flight that gets
# this far without crashing is a success.
starts:
  - {position: [9.94, -0.95, 2.2], yaw_deg: -21, reach_m: 74}  # 28.8 + 21.6 + 31.3 m of centre line
  - {position: [3.0, -0.9, 1.5], yaw_deg: 0, reach_m: 81}      # 35.7 + 21.6 + 31.3
  - {position: [38.7, 6.5, 1.5], yaw_deg: 90, reach_m: 41}     # 14.2 + 31.3
  - {position: [44.0, 20.7, 1.5], yaw_deg: 0, reach_m: 24}     # 26.0
materials:
  wall: {color: [214, 204, 178], color2: [170, 160, 140], texture: stripes, texture_scale_m: 0.5}
  floor: {color: [120, 100, 80], color2: [80, 66, 52], texture: checker, texture_scale_m: 0.6}
  ceiling: {color: [236, 236, 232], color2: [205, 205, 200], texture: checker, texture_scale_m: 1.2, noise: 0.03}
  door: {color: [150, 98, 60], color2: [110, 70, 42], texture: stripes, texture_scale_m: 0.2}
  pillar: {color: [160, 170, 182], color2: [110, 118, 128], texture: stripes, texture_scale_m: 0.3}
  cabinet: {color: [90, 120, 150], color2: [60, 80, 100], texture: bricks, texture_scale_m: 0.6}
  crate: {color: [190, 150, 80], color2: [120, 90, 40], texture: checker, texture_scale_m: 0.3}
  duct: {color: [130, 130, 130], color2: [90, 90, 90], texture: stripes, texture_scale_m: 0.2}
solids:
  # floor and ceiling slabs of the three segments
  - {box: {min: [-0.2, -2.4, -0.2], max: [40.2, 0.6, 0]}, material: floor}
  - {box: {min: [37.2, 0.6, -0.2], max: [40.2, 22.2, 0]}, material: floor}
  - {box: {min: [40.2, 19.2, -0.2], max: [70.2, 22.2, 0]}, material: floor}
  - {box: {min: [-0.2, -2.4, 3], max: [40.2, 0.6, 3.2]}, material: ceiling}
  - {box: {min: [37.2, 0.6, 3], max: [40.2, 22.2, 3.2]}, material: ceiling}
  - {box: {min: [40.2, 19.2, 3], max: [70.2, 22.2, 3.2]}, material: ceiling}
  # segment A along +x (y in [-2.2, 0.4]), west end wall
  - {box: {min: [-0.2, -2.4, 0], max: [40.2, -2.2, 3]}, material: wall}
  - {box: {min: [-0.2, 0.4, 0], max: [37.4, 0.6, 3]}, material: wall}
  - {box: {min: [-0.2, -2.2, 0], max: [0, 0.4, 3]}, material: wall}
  # segment B along +y (x in [37.4, 40.0])
  - {box: {min: [40, -2.2, 0], max: [40.2, 19.4, 3]}, material: wall}
  - {box: {min: [37.2, 0.6, 0], max: [37.4, 22.2, 3]}, material: wall}
  # segment C along +x (y in [19.4, 22.0]), east end wall
  - {box: {min: [37.4, 22, 0], max: [70.2, 22.2, 3]}, material: wall}
  - {box: {min: [40, 19.2, 0], max: [70.2, 19.4, 3]}, material: wall}
  - {box: {min: [70, 19.4, 0], max: [70.2, 22, 3]}, material: wall}
  # doorway in A at x = 20 (opening y in [-1.6, -0.2], 2.5 m high)
  - {box: {min: [20, -2.2, 0], max: [20.2, -1.6, 3]}, material: door}
  - {box: {min: [20, -0.2, 0], max: [20.2, 0.4, 3]}, material: door}
  - {box: {min: [20, -1.6, 2.5], max: [20.2, -0.2, 3]}, material: door}
  # doorway in B at y = 10 (opening x in [38.0, 39.4])
  - {box: {min: [37.4, 10, 0], max: [38, 10.2, 3]}, material: door}
  - {box: {min: [39.4, 10, 0], max: [40, 10.2, 3]}, material: door}
  - {box: {min: [38, 10, 2.5], max: [39.4, 10.2, 3]}, material: door}
  # doorway in C at x = 55 (opening y in [20.2, 21.6])
  - {box: {min: [55, 19.4, 0], max: [55.2, 20.2, 3]}, material: door}
  - {box: {min: [55, 21.6, 0], max: [55.2, 22, 3]}, material: door}
  - {box: {min: [55, 20.2, 2.5], max: [55.2, 21.6, 3]}, material: door}
  # pillars
  - {cylinder: {center: [14, 0.05], radius: 0.2, z: [0, 3]}, material: pillar}
  - {cylinder: {center: [28, -1.85], radius: 0.2, z: [0, 3]}, material: pillar}
  - {cylinder: {center: [38, 5], radius: 0.2, z: [0, 3]}, material: pillar}
  - {cylinder: {center: [39.4, 15], radius: 0.2, z: [0, 3]}, material: pillar}
  - {cylinder: {center: [48, 21.6], radius: 0.2, z: [0, 3]}, material: pillar}
  - {cylinder: {center: [62, 19.8], radius: 0.2, z: [0, 3]}, material: pillar}
  # side obstacles: cabinet, crates, bench, a duct under the ceiling
  - {box: {min: [24, -2.2, 0], max: [25, -1.6, 1.8]}, material: cabinet}
  - {box: {min: [39.2, 3, 0], max: [40, 4, 1]}, material: crate}
  - {box: {min: [45, 21.4, 0], max: [47, 22, 0.5]}, material: cabinet}
  - {box: {min: [32, -1, 2.6], max: [33, 0, 3]}, material: duct}
  - {box: {min: [37.4, 17, 0], max: [38.2, 17.8, 1.2]}, material: crate}
