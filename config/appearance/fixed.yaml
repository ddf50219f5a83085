# The look of config/sim.yaml in every episode (evaluation's default).
randomization: {enabled: false}
