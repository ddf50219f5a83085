# Summary of one finished episode of one agent (actor -> bag, evaluation).

uint8 END_CRASH=0       # the reward's crash flag: too close to an obstacle
uint8 END_COLLISION=1   # the simulator reported a collision or left the world's bounds
uint8 END_TIMEOUT=2     # max steps per episode reached (a truncation, not a terminal)
uint8 END_DISTANCE=3    # the distance cap of a validation flight was reached
uint8 END_ABORTED=4     # the run was stopped during the episode

std_msgs/Header header          # stamp: sim time of the episode's last observation
string agent                    # the agent's namespace
uint32 episode                  # episode counter
uint32 steps                    # actions taken in the episode
uint64 iteration                # the run's iteration at the episode's end: the learner's count of every agent's steps
                                # (continued by a resume) as of its latest weights, plus this agent's actions since
float64 cumulative_reward       # sum of the rewards of the episode (R_i of Eq. 14)
float64 safe_flight_distance_m  # path length flown before the episode ended, metres (D_i of Eq. 15)
uint8 end_reason                # one of END_*
float64 wall_time_s             # wall-clock duration of the episode, seconds
float64 time_per_metre_s        # wall_time_s / safe_flight_distance_m; NaN when no distance was flown
float32 greedy_probability      # probability of the greedy action at the episode's end (paper's epsilon)
uint32 policy_version           # PolicyWeights.version in use at the episode's end
uint64 memory_rss_bytes         # resident memory of the actor process at the episode's end
