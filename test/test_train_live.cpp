// rostest on a live training: the learner updates and its policy reaches the actor; a bad camera
// image gets an error and the pipeline keeps going; the learner killed mid-run, the actor keeps
// acting; the learner restarted with resume continues from its checkpoint.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <functional>
#include <mutex>
#include <string>

#include <unistd.h>

#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>
#include <sensor_msgs/Image.h>
#include <std_srvs/Trigger.h>

#include "wait_for.h"
#include "uav_dqn/Action.h"
#include "uav_dqn/Experience.h"
#include "uav_dqn/TrainStats.h"

namespace {

TEST(TrainLive, PolicyFlowsBadInputIsSkippedLearnerRestarts) {
  ros::NodeHandle nh;
  std::atomic<uint64_t> experiences{0}, updates{0}, env_steps{0};
  std::atomic<int64_t> first_updates_after_restart{-1};
  std::atomic<bool> restarted{false};
  std::atomic<uint32_t> policy_version{0};
  std::mutex m;
  std::vector<std::string> actor_errors;  // and warnings
  ros::Subscriber exp = nh.subscribe<uav_dqn::Experience>("/uav0/experience", 100, [&](const auto& e) {
    ++experiences;
    policy_version = std::max<uint32_t>(policy_version, e->policy_version);
  });
  ros::Subscriber stats = nh.subscribe<uav_dqn::TrainStats>("/learner/train_stats", 10, [&](const auto& s) {
    updates = s->updates;
    env_steps = s->env_steps;
    if (restarted && first_updates_after_restart < 0) first_updates_after_restart = static_cast<int64_t>(s->updates);
  });
  ros::Subscriber log = nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [&](const auto& l) {
    if (l->name == "/uav0/actor" && (l->level == rosgraph_msgs::Log::ERROR || l->level == rosgraph_msgs::Log::WARN)) {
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
  auto errorSeen = [&](const char* what) {
    std::lock_guard<std::mutex> lock(m);
    for (const auto& e : actor_errors)
      if (e.find(what) != std::string::npos) return true;
    return false;
  };
  auto allErrors = [&] {
    std::lock_guard<std::mutex> lock(m);
    std::string all;
    for (const auto& e : actor_errors) all += "[" + e + "] ";
    return all;
  };
  // Each bad image again until its error is reported (the actor throttles its error messages).
  int polls = 0;
  auto publishEvery20th = [&] {
    if (polls++ % 20 == 0) camera.publish(bad);  // 10 Hz
  };
  ASSERT_TRUE(waitFor([&] { return publishEvery20th(), errorSeen("is not rgb8"); }, 20.0))
      << "no error for an image of the wrong encoding; the actor's errors: " << allErrors();
  bad.encoding = "rgb8";
  bad.step = 309;
  bad.data.resize(100);
  ASSERT_TRUE(waitFor([&] { return publishEvery20th(), errorSeen("fewer than step x height"); }, 20.0))
      << "no error for an image with too few bytes; the actor's errors: " << allErrors();
  const uint64_t before = experiences;
  EXPECT_TRUE(waitFor([&] { return experiences > before + 20; }, 30.0)) << "the pipeline stopped after bad input";

  // An action the sim does not take is answered (StepInfo STALE) and the actor says so.
  ros::Publisher action = nh.advertise<uav_dqn::Action>("/uav0/action", 10);
  ASSERT_TRUE(waitFor([&] { return action.getNumSubscribers() > 0; }, 10.0));
  uav_dqn::Action stale;
  stale.episode = 0, stale.step = 0, stale.index = 12;  // no episode 0: always stale
  stale.source = uav_dqn::Action::SOURCE_SCRIPTED;
  ASSERT_TRUE(waitFor([&] { return (polls++ % 20 == 0 ? action.publish(stale) : void()), errorSeen("the sim ignored an action: stale"); },
                      20.0))
      << "the actor did not log the sim's answer to a stale action; its messages: " << allErrors();

  // The learner killed: the actor keeps acting (on its last policy).
  struct KillLearnerAtExit {  // no learner outlives the test, whatever fails
    ~KillLearnerAtExit() { std::system("rosnode kill /learner > /dev/null 2>&1"); }
  } kill_at_exit;
  const uint64_t updates_at_kill = updates;
  ASSERT_EQ(std::system("rosnode kill /learner > /dev/null 2>&1"), 0);
  ASSERT_TRUE(waitFor([&] { return stats.getNumPublishers() == 0; }, 20.0)) << "the learner did not go";
  const uint64_t after_kill = experiences;
  EXPECT_TRUE(waitFor([&] { return experiences > after_kill + 50; }, 30.0)) << "the actor stopped with the learner";

  // Restarted with resume: it continues from the checkpoint it wrote at shutdown, so its very first
  // report already counts the updates before the kill (a fresh learner would start from 0).
  ros::param::set("/learner/resume", true);
  restarted = true;
  const std::string restart_log = testing::TempDir() + "uav_dqn_learner_restart_" + std::to_string(::getpid()) + ".log";
  ASSERT_EQ(std::system(("rosrun uav_dqn learner_node __name:=learner > " + restart_log + " 2>&1 &").c_str()), 0);
  ASSERT_TRUE(waitFor([&] { return first_updates_after_restart >= 0; }, 120.0)) << "no report from the resumed learner";
  EXPECT_GE(first_updates_after_restart, static_cast<int64_t>(updates_at_kill))
      << "the resumed learner started from " << first_updates_after_restart << " updates, it had " << updates_at_kill;
  EXPECT_TRUE(waitFor([&] { return updates > static_cast<uint64_t>(first_updates_after_restart); }, 120.0))
      << "the resumed learner does not train";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_train_live");
  return RUN_ALL_TESTS();
}
