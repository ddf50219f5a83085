# What the simulator did on one lock-step (sim -> reward, and anyone). Published with the same stamp
# and counters as the camera images of the observation it leads to, so nodes can join them exactly.

std_msgs/Header header        # stamp: sim time of the observation; frame_id: the world frame (map)
uint32 episode                # episode counter (incremented by every reset)
uint32 step                   # step within the episode (0 = the first observation after reset)
int32 action                  # action index that led to this observation; -1 for the first one after reset
bool collision                # the body's sweep over this step hit the world's geometry
bool out_of_bounds            # the step would have left the world's bounds (also a collision)
float64 distance_m            # path length flown since the reset, in metres (stops at a collision)
geometry_msgs/Pose pose       # base_link in the world frame after the step
