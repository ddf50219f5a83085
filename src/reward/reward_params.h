// The reward's thresholds from the parameter server: the one reader of config/reward.yaml's keys
// and their defaults, for every node that judges depth as the reward does (the reward node, the
// sim's start check, policy_node's depth stop). Each node loads config/reward.yaml (its
// launch file's reward_config) into the namespace it passes here.
#pragma once

#include "common/params.h"
#include "reward/reward.h"

namespace uav_dqn {

// Throws ParamError naming a bad parameter (out of range, or an invalid combination).
reward::RewardConfig readRewardConfig(const Params& p);

}  // namespace uav_dqn
