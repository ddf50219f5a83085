# One discrete action for one lock-step of the simulator (actor -> sim).

# Where the action index came from.
uint8 SOURCE_RANDOM=0    # exploration: uniformly random action
uint8 SOURCE_GREEDY=1    # argmax of the policy's Q-values
uint8 SOURCE_SCRIPTED=2  # a fixed sequence (tests, demos, reference policies)

std_msgs/Header header   # stamp: the stamp of the observation this action answers (sim time)
uint32 episode           # episode counter of that observation
uint32 step              # step counter of that observation within its episode (0 = first frame after reset)
uint16 index             # action index in [0, num_actions): climb-major over the (climb, yaw) grid,
                         # index = climb_index * num_yaw + yaw_index
uint8 source             # one of SOURCE_*
float32 q_value          # Q(observation, index) of the acting policy; NaN when none was computed
