// flight_report under a slow publisher: the flights' worlds arrive after the last flight (late/),
// or never (never/). Late: flights.csv holds every world. Never: no flights.csv, the node exits.
#include <gtest/gtest.h>
#include <ros/ros.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "uav_dqn/EpisodeStats.h"
#include "uav_dqn/EpisodeWorld.h"
#include "wait_for.h"

namespace fs = std::filesystem;

namespace {

uav_dqn::EpisodeStats flight(uint32_t episode, double distance_m) {
  uav_dqn::EpisodeStats s;
  s.agent = "uav0", s.episode = episode, s.steps = 10, s.safe_flight_distance_m = distance_m;
  s.end_reason = uav_dqn::EpisodeStats::END_CRASH, s.wall_time_s = 1.0, s.time_per_metre_s = 1.0 / distance_m;
  return s;
}

uav_dqn::EpisodeWorld world(uint32_t episode, const std::string& arg, double reach_m) {
  uav_dqn::EpisodeWorld w;
  w.episode = episode, w.world = arg, w.name = arg, w.reach_m = reach_m;
  return w;
}

std::string readText(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

}  // namespace

TEST(FlightReport, AFlightIsWrittenWithItsWorldOrNotAtAll) {
  ros::NodeHandle nh, pnh("~");
  std::string dir;
  ASSERT_TRUE(pnh.getParam("dir", dir));
  fs::remove(fs::path(dir) / "late/flights.csv"), fs::remove(fs::path(dir) / "never/flights.csv");  // an earlier run's
  ros::Publisher late_stats = nh.advertise<uav_dqn::EpisodeStats>("late/episode_stats", 10);
  ros::Publisher late_world = nh.advertise<uav_dqn::EpisodeWorld>("late/episode_world", 10);
  ros::Publisher never_stats = nh.advertise<uav_dqn::EpisodeStats>("never/episode_stats", 10);
  ASSERT_TRUE(waitFor([&] { return late_stats.getNumSubscribers() > 0 && never_stats.getNumSubscribers() > 0 &&
                                   late_world.getNumSubscribers() > 0; }, 20.0));
  for (uint32_t e = 1; e <= 2; ++e) late_stats.publish(flight(e, 3.0 * e)), never_stats.publish(flight(e, 2.0));
  // The worlds 2 s after the last flight.
  ros::WallDuration(2.0).sleep();
  EXPECT_FALSE(fs::exists(fs::path(dir) / "late/flights.csv")) << "written before its worlds came";
  late_world.publish(world(1, "corridor:17", 42.0));
  late_world.publish(world(2, "hall:3", 0.0));
  ASSERT_TRUE(waitFor([&] { return fs::exists(fs::path(dir) / "late/flights.csv"); }, 20.0));
  const std::string csv = readText(fs::path(dir) / "late/flights.csv");
  EXPECT_NE(csv.find(",crash,corridor:17,42\n"), std::string::npos) << csv;
  EXPECT_NE(csv.find(",crash,hall:3,0\n"), std::string::npos) << csv;
  EXPECT_EQ(csv.find(",,"), std::string::npos) << "no empty field: " << csv;
  // never/: its wait (1 s) is long over; it wrote nothing and left the graph.
  ASSERT_TRUE(waitFor([&] { return never_stats.getNumSubscribers() == 0; }, 20.0)) << "the failed report is still running";
  EXPECT_FALSE(fs::exists(fs::path(dir) / "never/flights.csv"));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_flight_report");
  ros::AsyncSpinner spinner(1);
  spinner.start();
  return RUN_ALL_TESTS();
}
