# The view of a replayed policy on one recorded observation (replay_node -> replay/steps): the
# policy loaded from a checkpoint, run on exactly the observations of a recorded bag.

int32 NO_ACTION=-1   # recorded_action at an episode's last observation (nothing was done with it)

std_msgs/Header header   # stamp: the stamp of the recorded observation
string agent             # the recorded agent's namespace
uint32 episode           # the recorded episode counter
uint32 step              # the recorded step counter
int32 recorded_action    # the action recorded at this observation, or NO_ACTION
uint8 recorded_source    # Action.SOURCE_* of the recorded action
uint16 action            # the replayed policy's greedy action: argmax of q_values
float32[] q_values       # the replayed policy's Q(observation, a) for every action a
bool agrees              # action == recorded_action
float32 reward           # the recorded reward of the next observation (of the transition from here)
float32 td_error         # reward + gamma * max_a Q(next, a) (no bootstrap after a terminal)
                         # - Q(observation, recorded_action); NaN at an episode's last observation or
                         # when the next observation is not in the bag
