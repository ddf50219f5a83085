// rostest on a live training: the learner updates and its policy reaches the actor; a bad camera
// image gets an error and the pipeline keeps going; the learner killed mid-run, the actor keeps
// acting; the learner restarted with resume continues from its checkpoint.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <mutex>

#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Trigger.h>

#include "wait_for.h"
#include "uav_dqn/Experience.h"
#include "uav_dqn/TrainStats.h"

namespace {

TEST(TrainLive, PolicyFlowsBadInputIsSkippedLearnerRestarts) {
  ros::NodeHandle nh;
  std::atomic<uint64_t> experiences{0}, updates{0}, env_steps{0};
  std::atomic<uint32_t> policy_version{0};
  std::mutex m;
  std::vector<std::string> actor_errors;
  ros::Subscriber exp = nh.subscribe<uav_dqn::Experience>("/uav0/experience", 100, [&](const auto& e) {
    ++experiences;
    policy_version = std::max<uint32_t>(policy_version, e->policy_version);
  });
  ros::Subscriber stats = nh.subscribe<uav_dqn::TrainStats>("/learner/train_stats", 10, [&](const auto& s) {
    updates = s->updates;
    env_steps = s->env_steps;
  });
  ros::Subscriber log = nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [&](const auto& l) {
    if (l->name == "/uav0/actor" && l->level == rosgraph_msgs::Log::ERROR) {
      std::lock_guard<std::mutex> lock(m);
      actor_errors.push_back(l->msg);
    }
  });
  ros::Publisher camera = nh.advertise<sensor_msgs::Image>("/uav0/camera/rgb/image_raw", 10);
  ros::AsyncSpinner spinner(2);
  spinner.start();

  // The learner trains and a new policy reaches the actor.
  ASSERT_TRUE(waitFor([&] { return updates > 20 && policy_version > 1; }, 120.0))
      << "updates " << updates << ", policy version " << policy_version;

  // Bad input: a camera image of the wrong encoding and one whose data is short.
  ASSERT_TRUE(waitFor([&] { return camera.getNumSubscribers() > 0; }, 10.0));
  sensor_msgs::Image bad;
  bad.header.stamp = ros::Time::now();
  bad.encoding = "mono16";
  bad.width = bad.height = 103;
  bad.step = 206;
  bad.data.resize(206 * 103);
  camera.publish(bad);
  ros::WallDuration(1.2).sleep();  // the actor's error messages are throttled to one a second
  bad.encoding = "rgb8";
  bad.step = 309;
  bad.data.resize(100);
  camera.publish(bad);
  ASSERT_TRUE(waitFor([&] {
    std::lock_guard<std::mutex> lock(m);
    bool encoding = false, size = false;
    for (const auto& e : actor_errors) {
      encoding |= e.find("is not rgb8") != std::string::npos;
      size |= e.find("fewer than step x height") != std::string::npos;
    }
    return encoding && size;
  }, 10.0)) << "the actor did not report both bad images; its errors: " << [&] {
    std::lock_guard<std::mutex> lock(m);
    std::string all;
    for (const auto& e : actor_errors) all += "[" + e + "] ";
    return all;
  }();
  const uint64_t before = experiences;
  EXPECT_TRUE(waitFor([&] { return experiences > before + 20; }, 30.0)) << "the pipeline stopped after bad input";

  // The learner killed: the actor keeps acting (on its last policy).
  const uint64_t updates_at_kill = updates;
  ASSERT_EQ(std::system("rosnode kill /learner > /dev/null 2>&1"), 0);
  ASSERT_TRUE(waitFor([&] { return exp.getNumPublishers() > 0; }, 1.0));
  ros::WallDuration(1.0).sleep();
  const uint64_t after_kill = experiences;
  EXPECT_TRUE(waitFor([&] { return experiences > after_kill + 50; }, 30.0)) << "the actor stopped with the learner";

  // Restarted with resume: it continues from the checkpoint it wrote at shutdown.
  ros::param::set("/learner/resume", true);
  updates = 0;
  ASSERT_EQ(std::system("rosrun uav_dqn learner_node __name:=learner > /tmp/uav_dqn_learner_restart.log 2>&1 &"), 0);
  EXPECT_TRUE(waitFor([&] { return updates > updates_at_kill; }, 120.0))
      << "the resumed learner is at " << updates << " updates, it had " << updates_at_kill;
  std::system("rosnode kill /learner > /dev/null 2>&1");
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_train_live");
  return RUN_ALL_TESTS();
}
