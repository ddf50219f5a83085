# Periodic statistics of the learner (learner -> bag, evaluation).

std_msgs/Header header        # stamp: ROS time of the report
uint64 updates                # gradient updates done so far
uint64 env_steps              # transitions received from all agents so far
uint64 episodes               # episodes finished over all agents so far (a resumed run counts on)
float32 loss                  # mean loss over the updates since the last report
float32 mean_q                # mean Q(s, a) of the sampled batches since the last report
float32 max_q                 # max Q(s, a) of the sampled batches since the last report
float32 mean_abs_td_error     # mean |TD error| since the last report
float32 feature_std           # mean std of the backbone's features on the sampled batches (the feature noise's unit)
float32 beta                  # current importance-sampling exponent of prioritised replay (1 for uniform)
float32 greedy_probability    # the exploration schedule's probability of the greedy action now
uint32 buffer_size            # transitions in the replay buffer
uint32 buffer_capacity        # capacity of the replay buffer
float32 updates_per_s         # updates per wall second since the last report
float32 env_steps_per_s       # received transitions per wall second since the last report
uint32 policy_version         # version of the last published PolicyWeights
uint64 memory_rss_bytes       # resident memory of the learner process
