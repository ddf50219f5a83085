// rostest of evaluate.launch (test/evaluate.test): each validation flight arrives as EpisodeStats
// with a distance within the cap and a processing time per metre, and the report lists them all.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>

#include <ros/ros.h>

#include "wait_for.h"
#include "uav_dqn/EpisodeStats.h"

namespace fs = std::filesystem;

TEST(EvaluateLive, FlightsArePublishedAndReported) {
  ros::NodeHandle nh, pnh("~");
  std::string run_dir;
  int flights = 0;
  double cap = 0;
  ASSERT_TRUE(pnh.getParam("run_dir", run_dir));
  ASSERT_TRUE(pnh.getParam("flights", flights));
  ASSERT_TRUE(pnh.getParam("distance_cap_m", cap));
  fs::remove(fs::path(run_dir) / "flights.csv");  // a report left by an earlier run is not this one
  std::mutex m;
  std::vector<uav_dqn::EpisodeStats> seen;
  ros::Subscriber sub = nh.subscribe<uav_dqn::EpisodeStats>("/uav0/episode_stats", 10, [&](const auto& s) {
    std::lock_guard<std::mutex> lock(m);
    seen.push_back(*s);
  });
  ros::AsyncSpinner spinner(1);
  spinner.start();
  ASSERT_TRUE(waitFor([&] { std::lock_guard<std::mutex> lock(m); return seen.size() >= static_cast<size_t>(flights); }, 150.0))
      << "only " << seen.size() << " of " << flights << " flights";
  for (const auto& s : seen) {
    EXPECT_GT(s.safe_flight_distance_m, 0.0);
    EXPECT_LE(s.safe_flight_distance_m, cap + 0.41);  // the cap ends a flight within a step past it
    EXPECT_TRUE(std::isfinite(s.time_per_metre_s) && s.time_per_metre_s > 0) << s.time_per_metre_s;
    EXPECT_FLOAT_EQ(s.greedy_probability, 1.0f) << "validation flights are greedy";
    EXPECT_GT(s.steps, 0u);
  }
  const fs::path csv = fs::path(run_dir) / "flights.csv";
  ASSERT_TRUE(waitFor([&] { return fs::exists(csv); }, 10.0)) << csv << " was not written";
  std::ifstream f(csv);
  std::string line;
  std::getline(f, line);
  EXPECT_NE(line.find("safe_flight_distance_m,time_per_metre_s"), std::string::npos) << line;
  int rows = 0;
  while (std::getline(f, line)) ++rows;
  EXPECT_EQ(rows, flights);
  EXPECT_TRUE(fs::exists(fs::path(run_dir) / "flights.md"));
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "test_evaluate_live");
  return RUN_ALL_TESTS();
}
