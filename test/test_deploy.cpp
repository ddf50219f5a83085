// rostest: policy_node fails safe. It streams zero twist at its rate before it is enabled (images
// or not); enabled, it flies the policy's setpoints within the limits; without new images it
// hovers within image_timeout_s; an image it cannot take makes it hover; disabled, it hovers again.
// Its position setpoints (odometry given): none before the first odometry, the held pose whenever
// it does not fly (and when the odometry stops), the next step's pose (0.4 m on) while it flies.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <cstring>
#include <mutex>
#include <vector>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/Image.h>
#include <std_msgs/Bool.h>
#include <std_srvs/SetBool.h>

#include "wait_for.h"

namespace {

struct Received {
  ros::WallTime at;
  ros::Time stamp;  // the setpoint's header stamp: when policy_node decided it
  geometry_msgs::Twist twist;
};

bool zero(const geometry_msgs::Twist& t) {
  return t.linear.x == 0 && t.linear.y == 0 && t.linear.z == 0 && t.angular.x == 0 && t.angular.y == 0 && t.angular.z == 0;
}

sensor_msgs::Image image(const std::string& encoding, int seq) {
  sensor_msgs::Image img;
  img.header.stamp = ros::Time::now();
  img.header.seq = seq;
  img.encoding = encoding;
  img.width = 320, img.height = 180;
  const int channels = encoding == "16UC1" ? 2 : 3;
  img.step = img.width * channels;
  img.data.resize(img.step * img.height);
  for (size_t i = 0; i < img.data.size(); ++i) img.data[i] = static_cast<uint8_t>((i * 31 + seq * 7) % 251);
  return img;
}

// The odometry the test publishes: at (1, 2, 1.5) in "odom", heading +y (yaw 90 deg).
nav_msgs::Odometry odometry() {
  nav_msgs::Odometry o;
  o.header.stamp = ros::Time::now();
  o.header.frame_id = "odom";
  o.child_frame_id = "base_link";
  o.pose.pose.position.x = 1.0, o.pose.pose.position.y = 2.0, o.pose.pose.position.z = 1.5;
  o.pose.pose.orientation.z = std::sin(M_PI / 4), o.pose.pose.orientation.w = std::cos(M_PI / 4);
  return o;
}

double fromOdometry(const geometry_msgs::Pose& p) {  // distance from the odometry's position
  return std::hypot(p.position.x - 1.0, p.position.y - 2.0, p.position.z - 1.5);
}

bool held(const geometry_msgs::Pose& p) {  // the odometry's pose, exactly
  return fromOdometry(p) < 1e-9 && std::abs(p.orientation.z - std::sin(M_PI / 4)) < 1e-9 &&
         std::abs(p.orientation.w - std::cos(M_PI / 4)) < 1e-9;
}

}  // namespace

TEST(Deploy, FailsSafeAndFliesOnlyWhenEnabled) {
  ros::NodeHandle nh;
  std::vector<Received> got;
  ros::Subscriber cmd = nh.subscribe<geometry_msgs::TwistStamped>("/test/cmd_vel", 100, [&](const auto& m) {
    got.push_back({ros::WallTime::now(), m->header.stamp, m->twist});
    EXPECT_EQ(m->header.frame_id, "base_link");
  });
  std::vector<geometry_msgs::Pose> poses;
  ros::Subscriber pose_sub = nh.subscribe<geometry_msgs::PoseStamped>("/test/setpoint_position", 100, [&](const auto& m) {
    poses.push_back(m->pose);
    EXPECT_EQ(m->header.frame_id, "odom");
  });
  ros::Publisher images = nh.advertise<sensor_msgs::Image>("/test/image", 2);
  ros::Publisher odom = nh.advertise<nav_msgs::Odometry>("/test/odom", 2);
  ros::Publisher enable = nh.advertise<std_msgs::Bool>("/policy_node/enable", 1, true);
  ros::ServiceClient set_enabled = nh.serviceClient<std_srvs::SetBool>("/policy_node/set_enabled");
  ASSERT_TRUE(set_enabled.waitForExistence(ros::Duration(60.0))) << "policy_node did not start";
  ASSERT_TRUE(waitSpinning([&] { return images.getNumSubscribers() > 0 && !got.empty(); }, 30.0));
  ASSERT_TRUE(waitSpinning([&] { return odom.getNumSubscribers() > 0 && pose_sub.getNumPublishers() > 0; }, 30.0));
  waitSpinning([] { return false; }, 0.5);
  EXPECT_TRUE(poses.empty()) << "a position setpoint before any odometry";
  int seq = 0;
  bool send_odometry = true;
  auto feed = [&](double seconds, const std::string& encoding) {  // images and odometry at 10 Hz
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    while (ros::WallTime::now() < end) {
      images.publish(image(encoding, seq++));
      if (send_odometry) odom.publish(odometry());
      waitSpinning([] { return false; }, 0.1);
    }
  };

  // Disabled: zero twist at its rate, images or not.
  got.clear();
  feed(1.0, "bgr8");
  EXPECT_GE(got.size(), 15u) << "setpoints must stream at rate_hz (20) while disabled";
  for (const auto& r : got) EXPECT_TRUE(zero(r.twist)) << "a setpoint before enable: " << r.twist;
  poses.clear();
  feed(0.5, "bgr8");
  ASSERT_GE(poses.size(), 5u) << "position setpoints must stream at rate_hz once odometry arrives";
  for (const auto& p : poses) EXPECT_TRUE(held(p)) << "disabled, the position setpoint must hold the pose: " << p;

  // Enabled (the topic): the policy's setpoints, forward and within the limits (speed_mps 5 is
  // over every limit: max_speed 1 m/s, climb 0.5 m/s, yaw 60 deg/s).
  std_msgs::Bool on;
  on.data = true;
  enable.publish(on);
  got.clear();
  poses.clear();
  feed(1.5, "bgr8");
  size_t stepping = 0;
  for (const auto& p : poses)
    if (!held(p)) {
      ++stepping;
      EXPECT_NEAR(fromOdometry(p), 0.4, 1e-6) << "flying, the position setpoint is the next step's pose (0.4 m on)";
      EXPECT_GT(p.position.y, 2.0 + 0.3) << "heading +y, every action's step goes mostly +y";
    }
  EXPECT_GE(stepping, 15u) << "enabled and fed, the position setpoints should step";
  size_t flying = 0;
  for (const auto& r : got) {
    if (zero(r.twist)) continue;
    ++flying;
    EXPECT_GT(r.twist.linear.x, 0.0);
    EXPECT_LE(r.twist.linear.x, 1.0 + 1e-9);
    EXPECT_LE(std::abs(r.twist.linear.z), 0.5 + 1e-9);
    EXPECT_LE(std::abs(r.twist.angular.z), 60.0 * M_PI / 180.0 + 1e-9);
  }
  EXPECT_GE(flying, 15u) << "enabled and fed, it should fly";

  // The camera stops: hover within image_timeout_s (0.5 s) and one setpoint period.
  got.clear();
  const ros::WallTime stopped = ros::WallTime::now();
  waitSpinning([] { return false; }, 1.5);
  double first_zero = -1;
  for (const auto& r : got)
    if (zero(r.twist)) {
      first_zero = (r.at - stopped).toSec();
      break;
    }
  EXPECT_GE(first_zero, 0.0) << "no zero twist after the camera stopped";
  EXPECT_LE(first_zero, 0.5 + 0.1 + 0.1);
  ASSERT_FALSE(got.empty());
  EXPECT_TRUE(zero(got.back().twist));
  ASSERT_FALSE(poses.empty());
  EXPECT_TRUE(held(poses.back())) << "hovering, the position setpoint must hold the pose";

  // Images it cannot take (a depth encoding on the camera topic): hover.
  got.clear();
  feed(1.0, "16UC1");
  ASSERT_GE(got.size(), 10u);
  for (size_t i = 3; i < got.size(); ++i) EXPECT_TRUE(zero(got[i].twist)) << "flying on an image it refused";

  // Good images again, then disabled by the service: zero twist from then on.
  feed(1.0, "rgb8");
  EXPECT_FALSE(zero(got.back().twist)) << "rgb8 images should fly again";
  EXPECT_FALSE(held(poses.back())) << "rgb8 images should step again";
  send_odometry = false;  // the odometry stops: the twist flies on, the position setpoint holds
  feed(1.0, "rgb8");
  send_odometry = true;
  EXPECT_FALSE(zero(got.back().twist));
  EXPECT_TRUE(held(poses.back())) << "without fresh odometry the position setpoint must hold the pose";
  std_srvs::SetBool off;
  off.request.data = false;
  ASSERT_TRUE(set_enabled.call(off) && off.response.success);
  // A setpoint decided before the call returned may still be on its way: only the later ones count.
  const ros::Time off_at = ros::Time::now();
  got.clear();
  feed(1.0, "rgb8");
  size_t after = 0;
  for (const auto& r : got) {
    if (r.stamp <= off_at) continue;
    ++after;
    EXPECT_TRUE(zero(r.twist)) << "a setpoint after disable: " << r.twist;
  }
  EXPECT_GE(after, 15u);
}

// A policy that sees depth (deploy_depth.test: network.input depth, depth:=/test/depth): it acts
// on each depth image alone (no camera image is sent), flies once enabled, hovers on a depth image
// it cannot read, and when the depth images stop.
TEST(DeployDepth, FliesOnDepthImagesAloneAndFailsSafe) {
  ros::NodeHandle nh;
  std::vector<Received> got;
  ros::Subscriber cmd = nh.subscribe<geometry_msgs::TwistStamped>("/test/cmd_vel", 100, [&](const auto& m) {
    got.push_back({ros::WallTime::now(), m->header.stamp, m->twist});
  });
  ros::Publisher depth = nh.advertise<sensor_msgs::Image>("/test/depth", 2);
  sensor_msgs::Image seen;  // ~input: what the network sees, its depth channel
  ros::Subscriber input = nh.subscribe<sensor_msgs::Image>("/policy_node/input", 2, [&](const auto& m) { seen = *m; });
  ros::ServiceClient set_enabled = nh.serviceClient<std_srvs::SetBool>("/policy_node/set_enabled");
  ASSERT_TRUE(set_enabled.waitForExistence(ros::Duration(60.0))) << "policy_node did not start";
  ASSERT_TRUE(waitSpinning([&] { return depth.getNumSubscribers() > 0 && !got.empty(); }, 30.0));
  int seq = 0;
  auto feed = [&](double seconds, bool readable) {  // depth images at 10 Hz: 32FC1, 5 m to 8 m ahead
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    while (ros::WallTime::now() < end) {
      sensor_msgs::Image img;
      img.header.stamp = ros::Time::now();
      img.header.seq = seq++;
      img.width = 160, img.height = 90;
      img.encoding = readable ? "32FC1" : "rgb8";
      img.step = img.width * (readable ? 4 : 3);
      img.data.resize(img.step * img.height);
      if (readable)
        for (size_t i = 0; i < img.width * img.height; ++i) {
          const float d = 5.0f + static_cast<float>((i * 7 + seq) % 30) / 10.0f;
          std::memcpy(&img.data[i * 4], &d, 4);
        }
      depth.publish(img);
      waitSpinning([] { return false; }, 0.1);
    }
  };
  feed(1.0, true);
  for (const auto& r : got) EXPECT_TRUE(zero(r.twist)) << "a setpoint before enable: " << r.twist;
  std_srvs::SetBool on;
  on.request.data = true;
  ASSERT_TRUE(set_enabled.call(on) && on.response.success);
  got.clear();
  feed(1.5, true);
  size_t flying = 0;
  for (const auto& r : got) flying += !zero(r.twist);
  EXPECT_GE(flying, 15u) << "enabled and fed depth images, a depth policy should fly";
  // ~input is the depth channel alone (also for a policy with the valid channel): mono8 at the
  // input size (64), 5 to 8 m as min(d, 20 m) / 20 m in 8 bits.
  EXPECT_EQ(seen.encoding, "mono8");
  EXPECT_EQ(seen.width, 64u);
  ASSERT_EQ(seen.data.size(), 64u * 64u);
  for (uint8_t v : seen.data) ASSERT_TRUE(v >= 63 && v <= 103) << "depth channel value " << int(v);
  got.clear();
  feed(1.0, false);  // a depth topic sending rgb8: refused, hover
  ASSERT_GE(got.size(), 10u);
  for (size_t i = 3; i < got.size(); ++i) EXPECT_TRUE(zero(got[i].twist)) << "flying on a depth image it refused";
  feed(1.0, true);
  EXPECT_FALSE(zero(got.back().twist)) << "readable depth images should fly again";
  got.clear();
  waitSpinning([] { return false; }, 1.5);  // the depth images stop: hover within image_timeout_s
  ASSERT_FALSE(got.empty());
  EXPECT_TRUE(zero(got.back().twist));
}

// MAVROS's default wiring (deploy.launch's defaults): setpoint_velocity/cmd_vel is read in the
// local frame, so the node rotates its body-frame command by the odometry's heading and stamps it
// in the odometry's frame; without fresh odometry it cannot, and streams zero twist.
TEST(DeployLocal, SetpointsInTheLocalFrameFollowTheHeading) {
  ros::NodeHandle nh;
  std::vector<Received> got;
  std::vector<std::string> frames;
  ros::Subscriber cmd = nh.subscribe<geometry_msgs::TwistStamped>("/test/cmd_vel", 100, [&](const auto& m) {
    got.push_back({ros::WallTime::now(), m->header.stamp, m->twist});
    frames.push_back(m->header.frame_id);
  });
  ros::Publisher images = nh.advertise<sensor_msgs::Image>("/test/image", 2);
  ros::Publisher odom = nh.advertise<nav_msgs::Odometry>("/test/odom", 2);
  ros::ServiceClient set_enabled = nh.serviceClient<std_srvs::SetBool>("/policy_node/set_enabled");
  ASSERT_TRUE(set_enabled.waitForExistence(ros::Duration(60.0))) << "policy_node did not start";
  ASSERT_TRUE(waitSpinning([&] { return images.getNumSubscribers() > 0 && odom.getNumSubscribers() > 0 && !got.empty(); }, 30.0));
  int seq = 0;
  bool send_odometry = true;
  auto feed = [&](double seconds) {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(seconds);
    while (ros::WallTime::now() < end) {
      images.publish(image("bgr8", seq++));
      if (send_odometry) odom.publish(odometry());
      waitSpinning([] { return false; }, 0.1);
    }
  };
  std_srvs::SetBool on;
  on.request.data = true;
  ASSERT_TRUE(set_enabled.call(on));
  feed(0.5);
  got.clear(), frames.clear();
  feed(1.5);
  size_t flying = 0;
  for (size_t k = 0; k < got.size(); ++k) {
    if (zero(got[k].twist)) continue;
    ++flying;
    EXPECT_EQ(frames[k], "odom") << "a local-frame setpoint is stamped in the odometry's frame";
    // Heading +y: the forward speed (at most max_speed 1 m/s) goes along +y, nothing along x.
    EXPECT_NEAR(got[k].twist.linear.x, 0.0, 1e-9) << got[k].twist;
    EXPECT_GT(got[k].twist.linear.y, 0.0) << got[k].twist;
    EXPECT_LE(got[k].twist.linear.y, 1.0 + 1e-9);
    EXPECT_LE(std::abs(got[k].twist.angular.z), 60.0 * M_PI / 180.0 + 1e-9);
  }
  EXPECT_GE(flying, 15u) << "enabled, fed and with odometry, it should fly";
  // The odometry stops: no heading, so zero twist within image_timeout_s (0.5 s), images or not.
  send_odometry = false;
  feed(0.8);
  got.clear();
  feed(1.0);
  ASSERT_GE(got.size(), 15u);
  for (const auto& r : got) EXPECT_TRUE(zero(r.twist)) << "a local setpoint without odometry: " << r.twist;
  send_odometry = true;
  feed(1.0);
  EXPECT_FALSE(zero(got.back().twist)) << "it flies again once the odometry returns";
}

// The documented commands, as a user types them (README "Flying a real drone", docs/ros.md's
// recipe): every `rosservice call /policy_node/...` line runs as it is written, through the
// Python ROS tools a machine set up by scripts/setup.sh has (std_srvs' Python bindings among them),
// and takes effect.
TEST(DeployLocal, TheDocumentedCommandsWorkAsTyped) {
  std::vector<std::string> commands;
  for (const char* doc : {"/README.md", "/docs/ros.md"}) {
    std::ifstream f(std::string(UAV_DQN_SOURCE_DIR) + doc);
    bool in_section = false;
    for (std::string line; std::getline(f, line);) {
      if (line.rfind("## ", 0) == 0) in_section = line == "## Flying a real drone";
      const size_t at = line.find("rosservice call /policy_node/");
      if (!in_section || at == std::string::npos) continue;
      std::string cmd = line.substr(at);
      if (const size_t hash = cmd.find(" #"); hash != std::string::npos) cmd = cmd.substr(0, hash);
      while (!cmd.empty() && cmd.back() == ' ') cmd.pop_back();
      commands.push_back(cmd);
    }
  }
  ASSERT_GE(commands.size(), 3u) << "the docs' enable and disable commands were not found";
  ros::NodeHandle nh;
  bool enabled_seen = false;
  ros::Subscriber cmd = nh.subscribe<geometry_msgs::TwistStamped>("/test/cmd_vel", 100, [&](const auto&) {});
  for (const std::string& c : commands) {
    std::string out;
    FILE* p = popen(("timeout 30 " + c + " 2>&1").c_str(), "r");
    char buf[512];
    while (p && std::fgets(buf, sizeof buf, p)) out += buf;
    const int status = p ? pclose(p) : -1;
    EXPECT_EQ(status, 0) << c << "\n" << out;
    EXPECT_NE(out.find("success: True"), std::string::npos) << c << "\n" << out;
    const bool on = c.find(" true") != std::string::npos;
    EXPECT_NE(out.find(on ? "enabled" : "disabled"), std::string::npos) << c << "\n" << out;
    enabled_seen |= on;
  }
  EXPECT_TRUE(enabled_seen);
}

// A camera wider than the training's (120 deg against pedra's 80): with its camera_info the node
// flies the central 80 deg (16:9) of each image; without one, the whole image.
TEST(DeployFov, AWiderCameraIsCroppedToTheTrainedView) {
  ros::NodeHandle nh;
  const int W = 1280, H = 720;
  const double f = 0.5 * W / std::tan(60 * M_PI / 180);  // 120 deg across
  const int cw = static_cast<int>(std::lround(2 * f * std::tan(40 * M_PI / 180)));
  const int ch = static_cast<int>(std::lround(cw * 180.0 / 320));
  // White outside the trained view, black inside (3 px more on every side: the crop's rounding).
  sensor_msgs::Image img;
  img.encoding = "rgb8", img.width = W, img.height = H, img.step = W * 3;
  img.data.assign(static_cast<size_t>(img.step) * H, 255);
  for (int r = (H - ch) / 2 - 3; r < (H + ch) / 2 + 3; ++r)
    std::memset(&img.data[static_cast<size_t>(r) * img.step + 3 * ((W - cw) / 2 - 3)], 0, 3 * (cw + 6));
  sensor_msgs::CameraInfo info;
  info.width = W, info.height = H;
  info.K = {f, 0, 0.5 * (W - 1), 0, f, 0.5 * (H - 1), 0, 0, 1};
  int brightest = -1, inputs = 0;  // of the newest ~input
  ros::Subscriber input = nh.subscribe<sensor_msgs::Image>("/policy_node/input", 10, [&](const auto& in) {
    brightest = *std::max_element(in->data.begin(), in->data.end());
    ++inputs;
  });
  ros::Publisher images = nh.advertise<sensor_msgs::Image>("/test/image", 2);
  ros::Publisher infos = nh.advertise<sensor_msgs::CameraInfo>("/test/camera_info", 2);
  auto send = [&](bool with_info) {
    img.header.stamp = info.header.stamp = ros::Time::now();
    if (with_info) infos.publish(info);
    ros::WallDuration(0.02).sleep();
    images.publish(img);
  };
  // Without camera_info: the whole image, white borders and all.
  bool ok = waitSpinning([&] {
    send(false);
    return inputs > 0 && brightest > 200;
  }, 30.0);
  EXPECT_TRUE(ok) << "no input with the image's white borders (brightest " << brightest << ")";
  // With it: the central 80 deg, all black.
  ok = waitSpinning([&] {
    send(true);
    return brightest == 0;
  }, 30.0);
  EXPECT_TRUE(ok) << "the input still shows what lies outside the trained view (brightest " << brightest << ")";
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_deploy");
  return RUN_ALL_TESTS();
}
