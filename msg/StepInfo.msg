# What the simulator did on one lock-step (sim -> reward, and anyone). Published with the same stamp
# and counters as the camera images of the observation it leads to, so nodes can join them exactly.
# Every action gets one answer: STEPPED with the new observation, or another status (with the
# action's own episode and step, the current stamp, no images) saying why the drone did not move.

uint8 STEPPED = 0             # the action moved the drone (or a reset started the episode): images follow
uint8 STALE = 1               # the action was for another episode or step: ignored
uint8 OUT_OF_RANGE = 2        # the index lies outside the sim's action grid: refused
uint8 NO_EPISODE = 3          # no reset yet: refused

std_msgs/Header header        # stamp: the observation's (sim time; wall time with several agents); frame_id: map
uint32 episode                # episode counter (incremented by every reset)
uint32 step                   # step within the episode (0 = the first observation after reset)
int32 action                  # action index that led to this observation; -1 for the first one after reset
bool collision                # the body's sweep over this step hit the world's geometry
bool out_of_bounds            # the step would have left the world's bounds (also a collision)
float64 distance_m            # path length flown since the reset, in metres (stops at a collision)
geometry_msgs/Pose pose       # base_link in the world frame after the step
uint8 status                  # STEPPED, STALE, OUT_OF_RANGE or NO_EPISODE
string message                # why, when status is not STEPPED; empty otherwise
