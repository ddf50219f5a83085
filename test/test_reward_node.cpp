// rostest: the reward node's output for a hand-made depth image, its stamp and counters, and that
// images of the wrong encoding or size are skipped while the node keeps running.
#include <gtest/gtest.h>

#include <cstring>
#include <functional>

#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include "wait_for.h"
#include "uav_dqn/StepInfo.h"
#include "uav_dqn/StepReward.h"

namespace {

sensor_msgs::Image depthImage(const std::vector<float>& values, int w, int h, double stamp) {
  sensor_msgs::Image img;
  img.header.stamp = ros::Time(stamp);
  img.header.frame_id = "uav0/camera_optical_frame";
  img.encoding = "32FC1";
  img.width = w, img.height = h, img.step = w * 4;
  img.data.resize(values.size() * 4);
  std::memcpy(img.data.data(), values.data(), img.data.size());
  return img;
}

TEST(RewardNode, ComputesSkipsBadImagesAndKeepsRunning) {
  ros::NodeHandle nh;
  std::vector<uav_dqn::StepReward> got;
  ros::Subscriber sub = nh.subscribe<uav_dqn::StepReward>("reward", 10, [&](const auto& m) { got.push_back(*m); });
  ros::Publisher depth = nh.advertise<sensor_msgs::Image>("ground_truth/depth/image_raw", 10);
  ros::Publisher info = nh.advertise<uav_dqn::StepInfo>("step_info", 10);
  // No spinner thread: waitSpinning runs the callbacks in this thread, so `got` needs no lock.
  ASSERT_TRUE(waitSpinning([&] { return depth.getNumSubscribers() > 0 && info.getNumSubscribers() > 0 &&
                                   sub.getNumPublishers() > 0; }, 30.0));
  auto send = [&](const sensor_msgs::Image& img, uint32_t step, bool collision = false) {
    uav_dqn::StepInfo s;
    s.header.stamp = img.header.stamp;
    s.episode = 3, s.step = step, s.collision = collision;
    info.publish(s);
    depth.publish(img);
  };
  // The central 2x2 of a 4x4 image: 1, 2, 8, 30 m -> normalised 0.1 0.2 0.8 1.0 -> trimmed mean 0.5.
  const std::vector<float> good{0, 0, 0, 0, 0, 1, 2, 0, 0, 8, 30, 0, 0, 0, 0, 0};
  send(depthImage(good, 4, 4, 1.5), 7);
  ASSERT_TRUE(waitSpinning([&] { return got.size() == 1; }, 10.0));
  EXPECT_NEAR(got[0].reward, 0.5, 1e-6);
  EXPECT_EQ(got[0].header.stamp, ros::Time(1.5));
  EXPECT_EQ(got[0].episode, 3u);
  EXPECT_EQ(got[0].step, 7u);
  EXPECT_FALSE(got[0].crash);

  // Wrong encoding, an empty image and truncated data: skipped.
  sensor_msgs::Image rgb = depthImage(good, 4, 4, 1.6);
  rgb.encoding = "rgb8";
  send(rgb, 8);
  send(depthImage({}, 0, 0, 1.7), 9);
  sensor_msgs::Image truncated = depthImage(good, 4, 4, 1.8);
  truncated.data.resize(10);
  send(truncated, 10);
  EXPECT_FALSE(waitSpinning([&] { return got.size() > 1; }, 1.0));

  // Still running; a collision reported by the sim gives the crash reward.
  send(depthImage(good, 4, 4, 1.9), 11, true);
  ASSERT_TRUE(waitSpinning([&] { return got.size() == 2; }, 10.0));
  EXPECT_EQ(got[1].step, 11u);
  EXPECT_TRUE(got[1].collision);
  EXPECT_FLOAT_EQ(got[1].reward, uav_dqn::StepReward::CRASH_REWARD);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_reward_node");
  return RUN_ALL_TESTS();
}
