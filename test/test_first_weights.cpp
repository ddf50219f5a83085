// rostest: an actor whose connection to the learner never delivers the latched first weights (roscpp
// did that once in a training: the actor waited 18 minutes, the learner's link had sent 0 bytes)
// subscribes again and starts acting. The test plays the learner: it sends the weights to every
// connection of the actor but the first.
#include <gtest/gtest.h>

#include <atomic>
#include <mutex>
#include <string>
#include <vector>

#include <ros/package.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Log.h>

#include "learner/dqn.h"
#include "learner/learner_ros.h"
#include "uav_dqn/Experience.h"
#include "wait_for.h"

namespace {

TEST(FirstWeights, AnActorWhoseFirstConnectionGetsNothingSubscribesAgain) {
  namespace l = uav_dqn::learner;
  const l::LearnerConfig cfg = l::loadLearnerConfig(ros::package::getPath("uav_dqn") + "/test/config/tiny.yaml");
  const l::DqnLearner learner(cfg);
  ros::NodeHandle nh;
  const uav_dqn::PolicyWeights w = uav_dqn::LearnerRos::weightsMessage(learner, 1);
  std::atomic<int> connections{0};
  std::atomic<uint64_t> experiences{0};
  std::mutex m;
  std::vector<std::string> warnings;
  auto onConnect = [&](const ros::SingleSubscriberPublisher& link) {
    if (++connections > 1) link.publish(w);  // the first connection gets nothing
  };
  ros::Publisher weights = nh.advertise<uav_dqn::PolicyWeights>("/learner/policy_weights", 1, onConnect);
  ros::Subscriber exp = nh.subscribe<uav_dqn::Experience>("/uav0/experience", 100, [&](const auto&) { ++experiences; });
  ros::Subscriber log = nh.subscribe<rosgraph_msgs::Log>("/rosout", 100, [&](const auto& msg) {
    if (msg->name != "/uav0/actor" || msg->level != rosgraph_msgs::Log::WARN) return;
    std::lock_guard<std::mutex> lock(m);
    warnings.push_back(msg->msg);
  });
  ros::AsyncSpinner spinner(2);
  spinner.start();

  ASSERT_TRUE(waitFor([&] { return connections >= 1; }, 30.0)) << "the actor did not subscribe to the weights";
  ASSERT_TRUE(waitFor([&] { return experiences > 10; }, 40.0))
      << "the actor never acted: " << connections << " connection(s) to the weights";
  EXPECT_EQ(connections, 2) << "one new subscription was enough; the actor made more";
  std::lock_guard<std::mutex> lock(m);
  bool said = false;
  for (const std::string& s : warnings) said = said || s.find("subscribing again") != std::string::npos;
  EXPECT_TRUE(said) << "the actor did not say why it subscribed again";
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_first_weights");
  return RUN_ALL_TESTS();
}
