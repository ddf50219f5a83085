# Compact Living Room: four rooms (living room, dining room, kitchen, study) joined by doorways
# 1.2 m wide and 2.2 m high, densely furnished with sofas, tables, chairs, shelves, counters,
# lamps, plants and a pillar. 10 m x 8 m, 3 m high. Frame: REP 103, metres, floor at z = 0.
name: compact_living_room
resolution_m: 0.1
bounds: {min: [-0.2, -0.2, -0.2], max: [10.2, 8.2, 3.2]}
starts:
  - {position: [2.6, 2.9, 1.4], yaw_deg: 0}
  - {position: [3.8, 6.0, 1.5], yaw_deg: 180}   # sees 3.7 m (at -90 deg it faced the shelf from 1.3 m)
  - {position: [7.5, 3.2, 1.5], yaw_deg: 90}
  - {position: [7.0, 4.8, 1.5], yaw_deg: -45}   # sees 3.6 m (at 180 deg: 1.3 m)
materials:
  wall: {color: [222, 214, 196], color2: [180, 170, 150], texture: bricks, texture_scale_m: 0.8, noise: 0.04}
  floor: {color: [150, 112, 76], color2: [112, 82, 54], texture: stripes, texture_scale_m: 0.3}
  ceiling: {color: [240, 240, 236], color2: [210, 210, 205], texture: checker, texture_scale_m: 1.0, noise: 0.03}
  fabric: {color: [70, 110, 150], color2: [45, 70, 100], texture: noise, texture_scale_m: 0.2, noise: 0.08}
  wood: {color: [150, 100, 60], color2: [115, 75, 42], texture: stripes, texture_scale_m: 0.15}
  shelf: {color: [200, 180, 140], color2: [90, 60, 40], texture: bricks, texture_scale_m: 0.5}
  metal: {color: [175, 180, 188], color2: [120, 126, 134], texture: stripes, texture_scale_m: 0.25}
  lampshade: {color: [250, 230, 170], color2: [220, 200, 140], texture: plain}
  plant: {color: [60, 140, 60], color2: [30, 90, 30], texture: noise, texture_scale_m: 0.15, noise: 0.1}
  counter: {color: [225, 225, 225], color2: [150, 150, 160], texture: checker, texture_scale_m: 0.3}
solids:
  # floor and ceiling
  - {box: {min: [-0.2, -0.2, -0.2], max: [10.2, 8.2, 0]}, material: floor}
  - {box: {min: [-0.2, -0.2, 3], max: [10.2, 8.2, 3.2]}, material: ceiling}
  # outer walls
  - {box: {min: [-0.2, -0.2, 0], max: [10.2, 0, 3]}, material: wall}
  - {box: {min: [-0.2, 8, 0], max: [10.2, 8.2, 3]}, material: wall}
  - {box: {min: [-0.2, 0, 0], max: [0, 8, 3]}, material: wall}
  - {box: {min: [10, 0, 0], max: [10.2, 8, 3]}, material: wall}
  # inner wall x = 5 with doorways at y in [1.6, 2.8] and [5.4, 6.6] (2.2 m high)
  - {box: {min: [4.9, 0, 0], max: [5.1, 1.6, 3]}, material: wall}
  - {box: {min: [4.9, 2.8, 0], max: [5.1, 5.4, 3]}, material: wall}
  - {box: {min: [4.9, 6.6, 0], max: [5.1, 8, 3]}, material: wall}
  - {box: {min: [4.9, 1.6, 2.2], max: [5.1, 2.8, 3]}, material: wall}
  - {box: {min: [4.9, 5.4, 2.2], max: [5.1, 6.6, 3]}, material: wall}
  # wall y = 4.5 between living and dining room, doorway x in [1.4, 2.6]
  - {box: {min: [0, 4.4, 0], max: [1.4, 4.6, 3]}, material: wall}
  - {box: {min: [2.6, 4.4, 0], max: [4.9, 4.6, 3]}, material: wall}
  - {box: {min: [1.4, 4.4, 2.2], max: [2.6, 4.6, 3]}, material: wall}
  # wall y = 4.0 between kitchen and study, doorway x in [7.2, 8.4]
  - {box: {min: [5.1, 3.9, 0], max: [7.2, 4.1, 3]}, material: wall}
  - {box: {min: [8.4, 3.9, 0], max: [10, 4.1, 3]}, material: wall}
  - {box: {min: [7.2, 3.9, 2.2], max: [8.4, 4.1, 3]}, material: wall}
  # living room (x 0-4.9, y 0-4.4): sofa, coffee table, armchair, TV shelf, floor lamp, rug-side table
  - {box: {min: [0.3, 0.2, 0], max: [2.5, 1.1, 0.45]}, material: fabric}
  - {box: {min: [0.3, 0.2, 0], max: [2.5, 0.45, 0.95]}, material: fabric}
  - {box: {min: [1, 1.7, 0.4], max: [2, 2.3, 0.48]}, material: wood}
  - {box: {min: [1.4, 1.9, 0], max: [1.6, 2.1, 0.4]}, material: wood}
  - {box: {min: [3.3, 0.4, 0], max: [4.2, 1.3, 0.45]}, material: fabric}
  - {box: {min: [3.3, 0.4, 0], max: [3.55, 1.3, 0.9]}, material: fabric}
  - {box: {min: [0.05, 3, 0], max: [0.5, 4.3, 1.2]}, material: shelf}
  - {cylinder: {center: [4.45, 3.95], radius: 0.05, z: [0, 1.7]}, material: metal}   # one voxel column (a thinner pole holds no voxel)
  - {cylinder: {center: [4.45, 3.95], radius: 0.25, z: [1.7, 2]}, material: lampshade}
  - {box: {min: [3.6, 2.6, 0], max: [4.1, 3.1, 0.6]}, material: wood}
  # dining room (x 0-4.9, y 4.6-8): table, four chairs, cabinet, pendant lamp, plant
  - {box: {min: [1.4, 5.9, 0.72], max: [3.2, 6.9, 0.8]}, material: wood}
  - {box: {min: [1.5, 6, 0], max: [1.6, 6.1, 0.72]}, material: wood}
  - {box: {min: [3, 6.7, 0], max: [3.1, 6.8, 0.72]}, material: wood}
  - {box: {min: [1.6, 5.3, 0], max: [2.1, 5.8, 0.45]}, material: wood}
  - {box: {min: [1.6, 5.3, 0], max: [2.1, 5.4, 1]}, material: wood}
  - {box: {min: [2.6, 5.3, 0], max: [3.1, 5.8, 0.45]}, material: wood}
  - {box: {min: [2.6, 5.3, 0], max: [3.1, 5.4, 1]}, material: wood}
  - {box: {min: [1.6, 7, 0], max: [2.1, 7.5, 0.45]}, material: wood}
  - {box: {min: [1.6, 7.4, 0], max: [2.1, 7.5, 1]}, material: wood}
  - {box: {min: [2.6, 7, 0], max: [3.1, 7.5, 0.45]}, material: wood}
  - {box: {min: [2.6, 7.4, 0], max: [3.1, 7.5, 1]}, material: wood}
  - {box: {min: [4.3, 4.8, 0], max: [4.85, 6.2, 1.9]}, material: shelf}
  - {cylinder: {center: [2.35, 6.45], radius: 0.05, z: [2.2, 3]}, material: metal}   # the pendant's cord: one voxel column
  - {cylinder: {center: [2.35, 6.45], radius: 0.3, z: [1.9, 2.2]}, material: lampshade}
  - {cylinder: {center: [0.5, 7.5], radius: 0.3, z: [0, 1.1]}, material: plant}
  # kitchen (x 5.1-10, y 0-3.9): counters, upper cabinets, island, stools, fridge
  - {box: {min: [5.1, 0, 0], max: [9.9, 0.6, 0.9]}, material: counter}
  - {box: {min: [5.1, 0, 1.5], max: [9.9, 0.35, 2.2]}, material: counter}
  - {box: {min: [9.3, 0.6, 0], max: [9.95, 1.4, 2]}, material: metal}
  - {box: {min: [6.4, 1.8, 0], max: [8.4, 2.6, 0.9]}, material: counter}
  - {cylinder: {center: [6.8, 3], radius: 0.18, z: [0, 0.7]}, material: metal}
  - {cylinder: {center: [7.6, 3], radius: 0.18, z: [0, 0.7]}, material: metal}
  - {box: {min: [9.4, 2.8, 0], max: [9.95, 3.85, 1]}, material: counter}
  # study (x 5.1-10, y 4.1-8): bed, desk, chair, bookshelves, pillar, plant
  - {box: {min: [7.6, 5.6, 0], max: [9.95, 7.95, 0.55]}, material: fabric}
  - {box: {min: [9.7, 5.6, 0], max: [9.95, 7.95, 1.1]}, material: wood}
  - {box: {min: [5.2, 6.8, 0.72], max: [6.6, 7.9, 0.78]}, material: wood}
  - {box: {min: [5.2, 7.7, 0], max: [6.6, 7.9, 0.72]}, material: wood}
  - {box: {min: [5.7, 6.2, 0], max: [6.2, 6.7, 0.45]}, material: fabric}
  - {box: {min: [5.7, 6.2, 0], max: [6.2, 6.3, 1]}, material: fabric}
  - {box: {min: [5.15, 4.2, 0], max: [5.6, 5.2, 2]}, material: shelf}
  - {box: {min: [8.8, 4.2, 0], max: [9.95, 4.6, 1.8]}, material: shelf}
  - {cylinder: {center: [7, 5.4], radius: 0.15, z: [0, 3]}, material: metal}
  - {cylinder: {center: [9.6, 5], radius: 0.25, z: [0, 0.9]}, material: plant}
