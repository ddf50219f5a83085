# The reward of one observation (reward -> actor), Eqs. 9-13 of the paper: the depth image clipped at
# thresh and normalised, its central window sorted, the fraction lambda dropped at each end, the rest
# averaged into D_new. reward = CRASH_REWARD and crash = true when D_new < crash_threshold (or the
# simulator reported a collision), else reward = D_new.

float32 CRASH_REWARD=-1.0

std_msgs/Header header   # stamp: the stamp of the depth image (and of every message of this step)
uint32 episode           # episode counter of the observation
uint32 step              # step counter of the observation
float32 reward           # D_new in [0, 1], or CRASH_REWARD
float32 depth_score      # D_new, the trimmed mean of the normalised central depth window, in [0, 1]
bool crash               # D_new < crash_threshold: too close to an obstacle; the episode ends
bool collision           # the simulator reported a collision or out-of-bounds on this step; the episode ends
