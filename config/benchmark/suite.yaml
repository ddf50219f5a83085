# The held-out benchmark that scripts/experiment.py benchmark flies (docs/evaluation.md, "The benchmark").
# Fixed and versioned: the generated worlds of each range are pinned by their digest (world_tool
# digest) and the paper's worlds by their file's, so a change to the generator or to a world fails
# the benchmark (and test_world_set) instead of silently changing what a figure means; make a new
# suite name and new digests then.
name: indoor-v1
generator_version: 2
seed: 2000                  # evaluate.launch's seed: flight i of every policy starts at draw i
flights: 50                 # per world of the suite and range
distance_cap_m: 100
camera: pedra
appearance: fixed
training_range: 0-899999    # the seeds a training over the families may draw from
ranges:
  selection: 900000-900049  # for choosing checkpoints and hyper-parameters, as often as needed
  test: 950000-950049       # reported once, at the end, for the claims
families: [rooms, corridor, hall, office]   # flight i of a family flies its world FIRST + i
worlds: [long_corridor, compact_living_room]  # the paper's worlds, the same flights for both ranges
# The paper's worlds: the first 16 hex digits of the SHA-256 of config/worlds/NAME.yaml.
world_digests: {long_corridor: "8682b800b51f4bff", compact_living_room: "9a79c35af39286b3"}
digests:
  selection: {rooms: "54a3309de83f37d6", corridor: "aae8de3804a7254f", hall: "613dd27b220c0195", office: "a05e139dcc0c5c7a"}
  test: {rooms: "a86e589abce2591e", corridor: "fd236b613ed945c0", hall: "80d992e9f83e4edc", office: "6f6dd6fb23f7d35c"}
