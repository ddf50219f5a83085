#include "reward/reward_params.h"

#include "uav_dqn/StepReward.h"

namespace uav_dqn {

reward::RewardConfig readRewardConfig(const Params& p) {
  reward::RewardConfig c;
  c.thresh_m = p.number("thresh_m", c.thresh_m, 1e-3, 1e4);
  c.window_width_fraction = p.number("window_width_fraction", c.window_width_fraction, 1e-6, 1.0);
  c.window_height_fraction = p.number("window_height_fraction", c.window_height_fraction, 1e-6, 1.0);
  c.trim_fraction = p.number("trim_fraction", c.trim_fraction, 0.0, 0.499);
  c.crash_threshold = p.number("crash_threshold", c.crash_threshold, 0.0, 1.0);
  c.crash_reward = StepReward::CRASH_REWARD;
  const std::string why = c.validate();
  if (!why.empty()) throw ParamError("the reward's parameters under " + p.fullName("") + ": " + why);
  return c;
}

}  // namespace uav_dqn
