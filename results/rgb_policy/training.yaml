# How this policy was trained: improved seed 2 of results/generalization, on the families and the paper's worlds, 150,000 iterations (see results/generalization/commands.txt); exported in float32, so it flies as the benchmark flew its checkpoint.
camera: 'pedra'
appearance: 'randomized'
world: 'rooms:0-899999 corridor:0-899999 hall:0-899999 office:0-899999 long_corridor compact_living_room'
