// ROS wrapper of the depth reward: the depth image and the simulator's StepInfo of the same stamp
// in, StepReward out. An image of the wrong encoding or size is reported and skipped.
#pragma once

#include <memory>

#include <image_transport/image_transport.h>
#include <image_transport/subscriber_filter.h>
#include <message_filters/pass_through.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include "reward/reward.h"
#include "uav_dqn/StepInfo.h"

namespace uav_dqn {

class RewardRos {
 public:
  RewardRos(ros::NodeHandle nh, ros::NodeHandle pnh);  // throws ParamError when misconfigured

  // Checks an image against what the reward needs; returns what is wrong, or an empty string.
  static std::string checkImage(const sensor_msgs::Image& image, const reward::RewardConfig& config);

 private:
  void onStep(const sensor_msgs::Image::ConstPtr& depth, const StepInfo::ConstPtr& info);

  std::unique_ptr<reward::DepthReward> reward_;
  ros::Publisher reward_pub_;
  std::unique_ptr<image_transport::ImageTransport> it_;
  image_transport::SubscriberFilter depth_sub_;  // any transport: raw, compressedDepth, a remote camera's
  ros::Subscriber step_sub_;                         // StepInfo; STEPPED ones go on to the join
  message_filters::PassThrough<StepInfo> steps_;
  std::unique_ptr<message_filters::TimeSynchronizer<sensor_msgs::Image, StepInfo>> sync_;
};

}  // namespace uav_dqn
