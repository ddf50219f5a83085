# How this policy was trained (improved seed 1 of results/, long_corridor; see results/commands.txt).
camera: 'pedra'
appearance: 'randomized'
world: 'long_corridor'
