// rostest: the evaluation's wait for its recorder (common/connections.h) against a real run_recorder.
// Before the recorder runs, what is missing is named; once nothing is, a message published at once
// is in the bag (a recorder only registered with the master, or connected to some topics, loses it).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <ros/network.h>
#include <ros/ros.h>
#include <rosbag/bag.h>
#include <xmlrpcpp/XmlRpcClient.h>
#include <rosbag/view.h>

#include "common/connections.h"
#include "uav_dqn/Action.h"
#include "uav_dqn/EpisodeStats.h"
#include "wait_for.h"

namespace {

namespace fs = std::filesystem;

// How many messages of `topic` the node has received, by its own account (the slave API's
// getBusStats; a subscription's stats are [topic, [[connection id, bytes received, messages
// received, drops, ...], ...]]); negative: the node is not known or does not answer.
int messagesReceived(const std::string& node, const std::string& topic) {
  XmlRpc::XmlRpcValue args, result, payload;
  args[0] = ros::this_node::getName();
  args[1] = node;
  std::string host;
  uint32_t port = 0;
  if (!ros::master::execute("lookupNode", args, result, payload, false) ||
      !ros::network::splitURI(static_cast<std::string>(payload), host, port))
    return -1;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue caller, stats;
  caller[0] = ros::this_node::getName();
  const bool answered = client.execute("getBusStats", caller, stats);
  client.close();
  if (!answered || stats.getType() != XmlRpc::XmlRpcValue::TypeArray || stats.size() < 2) return -2;
  // roscpp answers [publish stats, subscribe stats] themselves; the slave API's form is [code, status, stats].
  XmlRpc::XmlRpcValue& subscriptions = stats[0].getType() == XmlRpc::XmlRpcValue::TypeInt ? stats[2][1] : stats[1];
  int n = 0;
  for (int i = 0; i < subscriptions.size(); ++i) {
    if (static_cast<std::string>(subscriptions[i][0]) != topic) continue;
    for (int c = 0; c < subscriptions[i][1].size(); ++c) n += static_cast<int>(subscriptions[i][1][c][2]);
  }
  return n;
}

std::vector<std::string> sorted(std::vector<std::string> v) {
  std::sort(v.begin(), v.end());
  return v;
}

TEST(Connections, RecordedTopicsFollowTheRecordersList) {
  ros::NodeHandle nh;
  ros::Publisher a = nh.advertise<uav_dqn::Action>("/list/a", 1), b = nh.advertise<uav_dqn::Action>("/list/b", 1);
  ros::param::set("/literal/topics", std::vector<std::string>{"/list/a", "b", "/list/none"});
  ros::param::set("/literal/regex", false);
  ros::param::set("/list/regexes/topics", std::vector<std::string>{"/list/.*"});
  // Names resolve in the recorder's namespace ("b" is /b here); topics nobody advertises are left out.
  EXPECT_EQ(sorted(uav_dqn::recordedTopics("/literal")), std::vector<std::string>{"/list/a"});
  ros::param::set("/list/literal/topics", std::vector<std::string>{"a", "b", "none"});
  ros::param::set("/list/literal/regex", false);
  EXPECT_EQ(sorted(uav_dqn::recordedTopics("/list/literal")), (std::vector<std::string>{"/list/a", "/list/b"}));
  EXPECT_EQ(sorted(uav_dqn::recordedTopics("/list/regexes")), (std::vector<std::string>{"/list/a", "/list/b"}));
  try {
    uav_dqn::recordedTopics("/nobody");
    ADD_FAILURE() << "a node without ~topics is taken for a recorder";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nobody/topics"), std::string::npos) << e.what();
  }
}

TEST(Connections, NothingMissingMeansTheRecorderGetsTheNextMessage) {
  ros::NodeHandle nh;
  ros::Publisher action = nh.advertise<uav_dqn::Action>("/flight/action", 10);
  ros::Publisher stats = nh.advertise<uav_dqn::EpisodeStats>("/flight/episode_stats", 10);
  const fs::path dir = fs::temp_directory_path() / ("uav_dqn_connections_" + std::to_string(getpid()));
  fs::remove_all(dir);
  ros::param::set("/rec/run_dir", dir.string());
  ros::param::set("/rec/bag_name", "flight");
  ros::param::set("/rec/regex", false);
  ros::param::set("/rec/topics", std::vector<std::string>{"/flight/action", "/flight/episode_stats"});
  const std::vector<std::string> topics = uav_dqn::recordedTopics("/rec");
  ASSERT_EQ(topics.size(), 2u);
  const std::string me = ros::this_node::getName();
  const std::string before = uav_dqn::missingConnection("/rec", topics);
  EXPECT_NE(before.find(me + " publishes /flight/"), std::string::npos) << before;
  EXPECT_NE(before.find("not yet to /rec"), std::string::npos) << before;
  EXPECT_EQ(uav_dqn::missingConnection("/rec", {"/flight/unadvertised"}), "nobody publishes /flight/unadvertised yet");

  const pid_t recorder = fork();
  ASSERT_GE(recorder, 0);
  if (recorder == 0) {
    execl(UAV_DQN_RUN_RECORDER, "run_recorder", "__name:=rec", static_cast<char*>(nullptr));
    _exit(127);
  }
  std::string missing = before;
  EXPECT_TRUE(waitFor([&] { return (missing = uav_dqn::missingConnection("/rec", topics)).empty(); }, 30.0)) << missing;
  // At once, as the first step of a flight follows the actor's wait.
  uav_dqn::Action a;
  a.index = 3;
  action.publish(a);
  uav_dqn::EpisodeStats s;
  s.episode = 7;
  stats.publish(s);
  // Interrupted once it holds both (not after a fixed sleep): what it received is in the bag.
  EXPECT_TRUE(waitFor([&] { return messagesReceived("/rec", "/flight/action") >= 1 &&
                                   messagesReceived("/rec", "/flight/episode_stats") >= 1; }, 30.0))
      << "the recorder did not receive both messages: it counts " << messagesReceived("/rec", "/flight/action") << " and "
      << messagesReceived("/rec", "/flight/episode_stats");
  kill(recorder, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(recorder, &status, 0), recorder);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "run_recorder's status " << status;

  rosbag::Bag bag(dir / "flight_0.bag", rosbag::bagmode::Read);
  std::vector<std::string> seen;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    seen.push_back(m.getTopic());
    if (auto x = m.instantiate<uav_dqn::Action>()) {
      EXPECT_EQ(x->index, 3);
    }
    if (auto x = m.instantiate<uav_dqn::EpisodeStats>()) {
      EXPECT_EQ(x->episode, 7u);
    }
  }
  EXPECT_EQ(sorted(seen), (std::vector<std::string>{"/flight/action", "/flight/episode_stats"}));
  bag.close();
  fs::remove_all(dir);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_connections");
  ros::AsyncSpinner spinner(1);  // this node's publishers accept the recorder's connections
  spinner.start();
  return RUN_ALL_TESTS();
}
