# How this policy was trained (the learner wrote it); evaluate.launch compares the camera
# and the action grid.
camera: 'd435'
appearance: 'randomized'
world: 'rooms:0-899999 corridor:0-899999 hall:0-899999 office:0-899999 long_corridor compact_living_room'
actions: 'pedra'
