# A policy for acting alone (learner -> actors, latched).

uint8 FORMAT_TORCH_ARCHIVE=0   # data is a LibTorch serialized archive of the network's parameters

std_msgs/Header header    # stamp: ROS time of publication
uint32 version            # increases with every publication; actors report it in Experience
uint64 updates            # learner updates behind these weights
uint64 env_steps          # transitions the learner had received from all agents at publication
float32 greedy_probability  # the exploration schedule's probability of the greedy action at env_steps
string algorithm          # configuration name, e.g. "improved" or "traditional"
string architecture       # architecture signature; an actor refuses weights of another architecture
uint8 format              # one of FORMAT_*
uint8[] data              # the serialized weights
