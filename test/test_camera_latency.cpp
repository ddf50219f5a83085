// rostest: the continuous sim's camera latency (camera_latency_s). Each camera image arrives when
// the sim's clock has run camera_latency_s past its stamp (the moment it was taken); the ground
// truth, the reward's, arrives at its stamp.
#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

#include <rosgraph_msgs/Clock.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include "wait_for.h"

TEST(CameraLatency, ImagesArriveTheLatencyAfterTheirStamp) {
  ros::NodeHandle nh;
  double clock_s = -1;
  std::vector<double> rgb_late, truth_late;  // sim time at arrival less the stamp
  ros::Subscriber clock = nh.subscribe<rosgraph_msgs::Clock>("/clock", 100, [&](const auto& c) { clock_s = c->clock.toSec(); });
  auto late = [&](std::vector<double>& into) {
    return [&into, &clock_s](const sensor_msgs::Image::ConstPtr& m) {
      if (clock_s >= 0) into.push_back(clock_s - m->header.stamp.toSec());
    };
  };
  ros::Subscriber rgb = nh.subscribe<sensor_msgs::Image>("/uav0/camera/rgb/image_raw", 100, late(rgb_late));
  ros::Subscriber truth = nh.subscribe<sensor_msgs::Image>("/uav0/ground_truth/depth/image_raw", 100, late(truth_late));
  ASSERT_TRUE(waitSpinning([&] { return rgb_late.size() >= 20 && truth_late.size() >= 20; }, 60.0))
      << rgb_late.size() << " camera images and " << truth_late.size() << " ground-truth images";
  // The clock goes out every physics step (10 ms), on its own topic: what the test has seen of it
  // when an image arrives is within a step of the image's due time.
  std::sort(rgb_late.begin(), rgb_late.end());
  std::sort(truth_late.begin(), truth_late.end());
  EXPECT_GE(rgb_late[rgb_late.size() / 10], 0.1 - 0.011);
  EXPECT_LE(rgb_late[rgb_late.size() * 9 / 10], 0.1 + 0.011);
  EXPECT_LE(truth_late[truth_late.size() * 9 / 10], 0.011);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_camera_latency");
  return RUN_ALL_TESTS();
}
