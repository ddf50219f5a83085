// rostest: a sim over a set of worlds (cycle order, a world per draw) follows its draws: the reset
// answers the draw's world, episode_world says it for every episode (what bags record), and rviz
// gets the new world's markers on every switch and only then.
#include <gtest/gtest.h>

#include <ros/ros.h>
#include <visualization_msgs/MarkerArray.h>

#include "uav_dqn/EpisodeWorld.h"
#include "uav_dqn/ResetEpisode.h"
#include "wait_for.h"

TEST(WorldSwitch, ResetsFollowTheSetAndMarkersFollowTheWorld) {
  ros::NodeHandle nh;
  std::vector<size_t> marker_points;  // the world marker's size of each world/markers message
  std::vector<uav_dqn::EpisodeWorld> worlds;
  ros::Subscriber markers = nh.subscribe<visualization_msgs::MarkerArray>("world/markers", 10, [&](const auto& m) {
    for (const auto& marker : m->markers)
      if (marker.ns == "world") marker_points.push_back(marker.points.size());
  });
  ros::Subscriber episode_world =
      nh.subscribe<uav_dqn::EpisodeWorld>("episode_world", 10, [&](const auto& w) { worlds.push_back(*w); });
  ros::ServiceClient reset = nh.serviceClient<uav_dqn::ResetEpisode>("reset");
  ASSERT_TRUE(reset.waitForExistence(ros::Duration(60.0)));
  ASSERT_TRUE(waitSpinning([&] { return marker_points.size() == 1 && episode_world.getNumPublishers() > 0; }, 30.0));

  const std::vector<std::string> expected{"corridor:0", "corridor:1", "corridor:1", "hall:5", "corridor:0"};
  const std::vector<uint32_t> draws{0, 1, 1, 2, 3};  // draw 3: the cycle starts again
  for (size_t i = 0; i < draws.size(); ++i) {
    uav_dqn::ResetEpisode srv;
    srv.request.start_index = uav_dqn::ResetEpisode::Request::DRAWN_START;
    srv.request.draw = draws[i];
    ASSERT_TRUE(reset.call(srv) && srv.response.success) << srv.response.message;
    EXPECT_EQ(srv.response.world, expected[i]) << "draw " << draws[i];
    EXPECT_TRUE(waitSpinning([&] { return worlds.size() == i + 1; }, 10.0)) << "no episode_world for reset " << i;
    if (worlds.size() == i + 1) {
      EXPECT_EQ(worlds.back().world, expected[i]);
      EXPECT_EQ(worlds.back().episode, srv.response.episode);
      EXPECT_EQ(worlds.back().name, expected[i].substr(0, expected[i].find(':')) + "_" + expected[i].substr(expected[i].find(':') + 1));
      EXPECT_DOUBLE_EQ(worlds.back().reach_m, srv.response.reach_m);
    }
  }
  // One marker message at the start and one per switch (draws 1, 2 and 3; the repeat of draw 1 is
  // no switch), each the world it switched to: corridor:0 again at the end.
  EXPECT_TRUE(waitSpinning([&] { return marker_points.size() >= 4; }, 10.0));
  ros::WallDuration(0.5).sleep();  // nothing more should come
  ros::spinOnce();
  ASSERT_EQ(marker_points.size(), 4u);
  EXPECT_NE(marker_points[0], marker_points[1]);
  EXPECT_NE(marker_points[1], marker_points[2]);
  EXPECT_EQ(marker_points[3], marker_points[0]);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_world_switch");
  return RUN_ALL_TESTS();
}
