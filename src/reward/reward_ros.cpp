#include "reward/reward_ros.h"

#include <sensor_msgs/image_encodings.h>

#include "common/params.h"
#include "reward/reward_params.h"
#include "common/wall_throttle.h"
#include "uav_dqn/StepReward.h"

namespace uav_dqn {

RewardRos::RewardRos(ros::NodeHandle nh, ros::NodeHandle pnh) {
  const Params p(pnh);
  const reward::RewardConfig c = readRewardConfig(p);
  // NaN (nothing within the camera's range) scores as thresh: a camera range shorter than thresh
  // would score "nothing hit" above a surface at the camera's range.
  double max_range_m = 0.0;
  if (nh.getParam("sim/camera/max_range_m", max_range_m) && max_range_m < c.thresh_m)
    throw ParamError("parameter " + p.fullName("thresh_m") + " (" + std::to_string(c.thresh_m) +
                     " m) exceeds the sim's camera range " + nh.resolveName("sim/camera/max_range_m") + " (" +
                     std::to_string(max_range_m) + " m): lower thresh_m or raise max_range_m");
  reward_ = std::make_unique<reward::DepthReward>(c);

  reward_pub_ = nh.advertise<StepReward>("reward", 10);
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  // image_transport: the depth stream may come compressed (~image_transport:=compressedDepth) or
  // from a remote camera; the raw transport keeps TCP_NODELAY.
  it_ = std::make_unique<image_transport::ImageTransport>(nh);
  depth_sub_.subscribe(*it_, "ground_truth/depth/image_raw", 5,
                       image_transport::TransportHints("raw", hints, ros::NodeHandle(pnh)));
  // Refused actions are answered with a StepInfo too (no depth image follows): only steps join.
  step_sub_ = nh.subscribe<StepInfo>("step_info", 5, [this](const StepInfo::ConstPtr& info) {
    if (info->status == StepInfo::STEPPED) steps_.add(info);
  }, ros::VoidConstPtr(), hints);
  sync_ = std::make_unique<message_filters::TimeSynchronizer<sensor_msgs::Image, StepInfo>>(depth_sub_, steps_, 10);
  sync_->registerCallback(&RewardRos::onStep, this);
  ROS_INFO("reward: thresh %.2f m, central window %.2f x %.2f of the image, lambda %.3f, crash below %.3f", c.thresh_m,
           c.window_width_fraction, c.window_height_fraction, c.trim_fraction, c.crash_threshold);
}

std::string RewardRos::checkImage(const sensor_msgs::Image& image, const reward::RewardConfig& config) {
  if (image.encoding != sensor_msgs::image_encodings::TYPE_32FC1)
    return "encoding '" + image.encoding + "' is not 32FC1 (depth in metres, REP 118)";
  if (image.is_bigendian != (__BYTE_ORDER__ == __ORDER_BIG_ENDIAN__)) return "byte order differs from this host's";
  if (image.step < image.width * 4 || image.step % 4 != 0) return "row step " + std::to_string(image.step) + " is invalid";
  if (image.data.size() < static_cast<size_t>(image.step) * image.height)
    return "data holds " + std::to_string(image.data.size()) + " bytes, fewer than step x height";
  if (image.width == 0 || image.height == 0)
    return "size " + std::to_string(image.width) + "x" + std::to_string(image.height) + " is empty";
  return {};
}

void RewardRos::onStep(const sensor_msgs::Image::ConstPtr& depth, const StepInfo::ConstPtr& info) {
  const std::string problem = checkImage(*depth, reward_->config());
  if (!problem.empty()) {
    ROS_ERROR_WALL_THROTTLE(1.0, "reward: skipping depth image of episode %u step %u: %s", info->episode, info->step,
                       problem.c_str());
    return;
  }
  const reward::RewardResult r = reward_->compute(reinterpret_cast<const float*>(depth->data.data()), depth->width,
                                                  depth->height, depth->step / 4);
  StepReward msg;
  msg.header = depth->header;
  msg.episode = info->episode;
  msg.step = info->step;
  msg.depth_score = static_cast<float>(r.depth_score);
  msg.crash = r.crash;
  msg.collision = info->collision || info->out_of_bounds;
  msg.reward = (r.crash || msg.collision) ? StepReward::CRASH_REWARD : static_cast<float>(r.reward);
  reward_pub_.publish(msg);
}

}  // namespace uav_dqn
