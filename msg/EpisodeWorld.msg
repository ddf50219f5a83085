# Which world an episode flies in (sim -> bag, evaluation): published at every reset, latched, so
# that a bag of a training or of flights over a set of worlds says where each episode was.

std_msgs/Header header   # stamp: the episode's first observation; frame_id: map
uint32 episode           # the sim's episode counter (StepInfo.episode)
string world             # the world argument, e.g. corridor:17, long_corridor or a file path
string name              # the world's own name (corridor_17, long_corridor)
float64 reach_m          # how far a flight from this episode's start can get before the world ends (0: no end)
