# One observation of one agent and what the actor did with it (actor -> learner). A transition is two
# consecutive Experience messages of the same agent and episode: (observation_t, action_t) from the
# first, (reward, terminal, truncated, observation_{t+1}) from the second. Frames are never sent twice.

uint16 NO_ACTION=65535   # action value of the last observation of an episode (nothing was done with it)

std_msgs/Header header          # stamp: sim time of the observation
string agent                    # the agent's namespace (e.g. "uav0"); transitions never mix agents
uint32 episode                  # episode counter
uint32 step                     # step within the episode (0 = first observation after reset)
sensor_msgs/Image observation   # the image the policy saw, rgb8, already resized to the network's input
float32 reward                  # reward received on arriving at this observation (0 at step 0)
bool terminal                   # the episode ended here by a crash or collision: do not bootstrap
bool truncated                  # the episode ended here by its time limit: bootstrap through it
uint16 action                   # action taken at this observation, or NO_ACTION at an episode's end
uint8 action_source             # Action.SOURCE_* of that action
float32 greedy_probability      # probability of the greedy action when it was chosen (paper's epsilon)
uint32 policy_version           # PolicyWeights.version the actor acted with (0 = initial weights)
float32[] recurrent_h           # LSTM hidden state before this step (empty for non-recurrent policies)
float32[] recurrent_c           # LSTM cell state before this step (empty for non-recurrent policies)
