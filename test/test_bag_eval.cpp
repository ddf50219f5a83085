// Eqs. 14-17 by hand, and bag_eval on bags written here with known episodes; its errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <tuple>

#include <rosbag/bag.h>

#include <opencv2/imgcodecs.hpp>

#include "file_text.h"
#include "evaluation/metrics.h"
#include "evaluation/plot.h"
#include "uav_dqn/Action.h"
#include "uav_dqn/EpisodeStats.h"
#include "uav_dqn/StepInfo.h"
#include "uav_dqn/StepReward.h"
#include "uav_dqn/TrainStats.h"

using namespace uav_dqn::evaluation;
namespace fs = std::filesystem;

TEST(Metrics, TrimmedMeanAndEqs14To17) {
  // 20 values 1..20: 5 % of 20 is one value at each end -> mean of 2..19 = 10.5.
  std::vector<double> v;
  for (int i = 1; i <= 20; ++i) v.push_back(i);
  EXPECT_DOUBLE_EQ(trimmedMean(v, 0.05), 10.5);
  EXPECT_DOUBLE_EQ(trimmedMean({4, 1, 7}, 0.05), 4.0);  // floor(0.15) = 0 dropped
  std::vector<EpisodeRecord> e(25);
  for (int i = 0; i < 25; ++i) {
    e[i].cumulative_reward = i < 5 ? -1.0 : i - 4;  // stable phase from index 5: 1..20
    e[i].distance_m = i < 5 ? 50.0 : 2.0 * (i - 4);
    e[i].end_time_s = i;
  }
  const RunMetrics m = computeMetrics(e, 5);
  EXPECT_DOUBLE_EQ(m.r_ave, 10.5);
  EXPECT_DOUBLE_EQ(m.d_ave, 21.0);
  EXPECT_DOUBLE_EQ(m.r_max, 20.0);
  EXPECT_DOUBLE_EQ(m.d_max, 50.0);  // over all episodes
  EXPECT_EQ(stablePhaseStart(e, 4.5), 5u);
  EXPECT_EQ(stablePhaseStart(e, -1), 0u);
  EXPECT_THROW(computeMetrics(e, 25), std::invalid_argument);
  EXPECT_THROW(computeMetrics({}, 0), std::invalid_argument);
  EXPECT_DOUBLE_EQ(improvementPercent(10.0, 12.5), 25.0);
  EXPECT_DOUBLE_EQ(improvementPercent(-2.0, -1.0), 50.0);
}

namespace {

// Mean row of the pixels of exactly this colour (-1 when there are none).
double meanRowOf(const cv::Mat& img, const cv::Scalar& c) {
  double sum = 0;
  int n = 0;
  for (int v = 0; v < img.rows; ++v)
    for (int u = 0; u < img.cols; ++u) {
      const cv::Vec3b p = img.at<cv::Vec3b>(v, u);
      if (p[0] == c[0] && p[1] == c[1] && p[2] == c[2]) sum += v, ++n;
    }
  return n ? sum / n : -1;
}

}  // namespace

TEST(Plot, ALongLegendMakesTheImageTallerInsteadOfCoveringThePlot) {
  // 50 labelled flights (as flight_steps draws them) against the same flights unlabelled: the
  // plotting area must come out the same pixels, the legend above it.
  auto draw = [](bool labelled) {
    auto plot = std::make_unique<LinePlot>("flights", "x", "y");
    for (int i = 0; i < 50; ++i)
      plot->add({labelled ? std::to_string(i) + ": 12.3 m, collision" : "", {0.0, 10.0}, {i * 0.2, i * 0.2 + 1.0},
                 paletteColour(i), 2});
    const cv::Mat img = plot->render();
    return std::make_pair(std::move(plot), img);
  };
  const auto [labelled, with_legend] = draw(true);
  const auto [unlabelled, without] = draw(false);
  EXPECT_EQ(without.rows, 540);
  EXPECT_GT(with_legend.rows, 540);
  ASSERT_EQ(labelled->area().size(), unlabelled->area().size());
  const cv::Mat a = with_legend(labelled->area()), b = without(unlabelled->area());
  EXPECT_EQ(cv::countNonZero(cv::Mat(a != b).reshape(1)), 0) << "the legend covers the plot";
}

TEST(Plot, CurvesPassThroughTheirPoints) {
  LinePlot plot("t", "x", "y", 640, 400);
  Series s{"rising", {}, {}, cv::Scalar(200, 0, 0), 3};
  for (int i = 0; i <= 10; ++i) s.x.push_back(i), s.y.push_back(2.0 * i);
  plot.add(s);
  const cv::Mat img = plot.render();
  ASSERT_EQ(img.cols, 640);
  ASSERT_EQ(img.rows, 400);
  for (int i = 0; i <= 10; ++i) {
    const cv::Point p = plot.toPixel(i, 2.0 * i);
    const cv::Vec3b px = img.at<cv::Vec3b>(p);
    EXPECT_GT(px[0], 150) << "no curve at point " << i;
    EXPECT_LT(px[2], 100) << "no curve at point " << i;
  }
  EXPECT_LT(plot.toPixel(10, 20).y, plot.toPixel(0, 0).y);  // rising: up the image
  EXPECT_LT(plot.toPixel(0, 0).x, plot.toPixel(10, 20).x);
  LinePlot empty("t", "x", "y");
  empty.add({"nan", {1.0}, {std::nan("")}, cv::Scalar(0, 0, 0), 1});
  EXPECT_THROW(empty.render(), std::invalid_argument);
  EXPECT_THROW(empty.add({"bad", {1.0, 2.0}, {1.0}, cv::Scalar(0, 0, 0), 1}), std::invalid_argument);
  EXPECT_EQ(movingAverage({1, 3, 5, 7}, 2), (std::vector<double>{1, 2, 4, 6}));
  // A backdrop: its cells drawn grey under the series, its extent inside the axes.
  LinePlot map("t", "x", "y", 640, 400);
  map.add({"", {0.0, 1.0}, {0.0, 1.0}, cv::Scalar(200, 0, 0), 1});
  cv::Mat cells = cv::Mat::zeros(2, 4, CV_8UC1);
  cells.at<uint8_t>(1, 3) = 255;  // x in [4.5, 5), y in [0.5, 1)
  map.setBackdrop({cells, 3.0, 0.0, 0.5});
  const cv::Mat m = map.render();
  const cv::Vec3b grey = m.at<cv::Vec3b>(map.toPixel(4.75, 0.75)), empty_cell = m.at<cv::Vec3b>(map.toPixel(3.75, 0.75));
  EXPECT_EQ(grey, cv::Vec3b(190, 190, 190));
  EXPECT_EQ(empty_cell, cv::Vec3b(255, 255, 255));
  EXPECT_LT(map.toPixel(5.0, 1.0).x, 640 - 30);  // the backdrop's right edge is on the plot
  EXPECT_THROW(map.setBackdrop({cv::Mat::zeros(2, 2, CV_32F), 0, 0, 1}), std::invalid_argument);
  EXPECT_THROW(map.setBackdrop({cells, 0, 0, 0}), std::invalid_argument);
}

namespace {

const std::string kBagEval = UAV_DQN_BAG_EVAL;

fs::path dir() {
  const fs::path d = fs::temp_directory_path() / ("uav_dqn_bag_eval_" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

// A run of 20 episodes with returns base+1 .. base+20 and distances twice that, learning from the
// start (a TrainStats with updates before the first episode).
void writeRun(const std::string& path, double base) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  uav_dqn::TrainStats t;
  t.updates = 1;
  bag.write("/learner/train_stats", ros::Time(1.0), t);
  for (int i = 1; i <= 20; ++i) {
    uav_dqn::EpisodeStats s;
    s.header.stamp = ros::Time(1.0 + i);
    s.agent = "uav0";
    s.episode = i;
    s.cumulative_reward = base + i;
    s.safe_flight_distance_m = 2 * (base + i);
    s.memory_rss_bytes = 1048576u * (100 + i);
    bag.write("/uav0/episode_stats", s.header.stamp, s);
  }
  bag.close();
}

// A run with a real random phase: 5 episodes (returns 100, far above the rest) before the learner's
// first update at t = 6.5 (TrainStats updates = 0 before it), then 15 episodes with returns 6..20.
void writeRunWithRandomPhase(const std::string& path) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  uav_dqn::TrainStats t;
  t.updates = 0;
  bag.write("/learner/train_stats", ros::Time(1.0), t);
  for (int i = 1; i <= 20; ++i) {
    if (i == 6) {
      t.updates = 1;
      bag.write("/learner/train_stats", ros::Time(6.5), t);
    }
    uav_dqn::EpisodeStats s;
    s.header.stamp = ros::Time(1.0 + i);
    s.agent = "uav0";
    s.episode = i;
    s.cumulative_reward = i <= 5 ? 100.0 : i;
    s.safe_flight_distance_m = 2 * s.cumulative_reward;
    bag.write("/uav0/episode_stats", s.header.stamp, s);
  }
  bag.close();
}

std::pair<int, std::string> run(const std::string& args, const std::string& tool = kBagEval) {
  std::string out;
  FILE* p = popen((tool + " " + args + " 2>&1").c_str(), "r");
  char buf[512];
  while (std::fgets(buf, sizeof(buf), p)) out += buf;
  const int status = pclose(p);
  return {WEXITSTATUS(status), out};
}

}  // namespace

TEST(BagEval, KnownEpisodesGiveExactValuesAndPercentages) {
  const fs::path d = dir();
  writeRun((d / "a.bag").string(), 0.0);   // returns 1..20: R_ave 10.5, R_max 20, D_ave 21, D_max 40
  writeRun((d / "b.bag").string(), 10.0);  // returns 11..30: R_ave 20.5, R_max 30, D_ave 41, D_max 60
  const auto [status, out] = run((d / "a.bag").string() + " " + (d / "b.bag").string() + " --out " + (d / "out").string());
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("R_ave 10.5000  D_ave 21.000 m  R_max 20.0000  D_max 40.000 m  peak memory 120.0 MiB"),
            std::string::npos) << out;
  EXPECT_NE(out.find("| R_ave | 10.5000 | 20.5000 | +95.2 % |"), std::string::npos) << out;
  EXPECT_NE(out.find("| D_max (m) | 40.0000 | 60.0000 | +50.0 % |"), std::string::npos) << out;
  std::ifstream csv(d / "out" / (d.filename().string() + "_a_episodes.csv"));
  std::string header, line;
  std::getline(csv, header);
  int rows = 0;
  while (std::getline(csv, line)) ++rows;
  EXPECT_EQ(rows, 20);
  EXPECT_NE(header.find("cumulative_reward"), std::string::npos);
  std::ifstream metrics(d / "out" / (d.filename().string() + "_b_metrics.csv"));
  std::getline(metrics, header), std::getline(metrics, line);
  EXPECT_NE(line.find(",20,0,20.5,41,30,60,"), std::string::npos) << line;
  // The plots: valid PNGs with both runs' smoothed curves, b's above a's (higher returns).
  const std::string prefix = (d / "out" / (d.filename().string() + "_a_vs_" + d.filename().string() + "_b_")).string();
  for (const std::string name : {"reward", "distance", "memory"}) {
    const cv::Mat img = cv::imread(prefix + name + ".png");
    ASSERT_FALSE(img.empty()) << prefix + name + ".png is not a readable PNG";
    EXPECT_EQ(img.cols, 960);
    EXPECT_EQ(img.rows, 540);
    const double row_a = meanRowOf(img, paletteColour(0)), row_b = meanRowOf(img, paletteColour(1));
    EXPECT_GT(row_a, 0) << name << ": no curve of run a";
    EXPECT_GT(row_b, 0) << name << ": no curve of run b";
    if (name != "memory") {
      EXPECT_LT(row_b, row_a) << name << ": run b's curve is not above run a's";
    }
  }
  fs::remove_all(d);
}

// The stable phase starts at the first episode that ends after the first update: the random
// phase's five episodes (returns 100) must not count. A detector that never fires would give an
// R_ave of 35.5 over all 20 episodes instead of 13.0 over episodes 6..20.
TEST(BagEval, StablePhaseStartsAfterTheRandomPhase) {
  const fs::path d = dir();
  writeRunWithRandomPhase((d / "r.bag").string());
  const auto [status, out] = run((d / "r.bag").string() + " --out " + (d / "out").string());
  ASSERT_EQ(status, 0) << out;
  std::ifstream metrics(d / "out" / (d.filename().string() + "_r_metrics.csv"));
  std::string header, line;
  std::getline(metrics, header), std::getline(metrics, line);
  // bag, episodes, stable_from, r_ave, d_ave_m, r_max, d_max_m: 15 stable episodes, 5% trim drops none.
  EXPECT_NE(line.find(",20,5,13,26,100,200,"), std::string::npos) << header << "\n" << line;
  fs::remove_all(d);
}

// A training with demonstrations: episodes whose actions were the rule's (SOURCE_SCRIPTED on
// /AGENT/action) are left out of the metrics and the series, which are the policy's own. The run of
// writeRun (returns 1..20) with two more episodes of uav0 flown by the rule (returns 1000), and an
// episode of another agent with the same number flown by its policy (it stays).
TEST(BagEval, DemonstrationEpisodesAreLeftOut) {
  const fs::path d = dir();
  {
    rosbag::Bag bag((d / "demo.bag").string(), rosbag::bagmode::Write);
    uav_dqn::TrainStats t;
    t.updates = 1;
    bag.write("/learner/train_stats", ros::Time(1.0), t);
    for (int i = 1; i <= 22; ++i) {
      const bool rule = i == 4 || i == 9;
      uav_dqn::Action a;
      a.episode = i, a.source = rule ? uav_dqn::Action::SOURCE_SCRIPTED : uav_dqn::Action::SOURCE_GREEDY;
      bag.write("/uav0/action", ros::Time(0.5 + i), a);
      uav_dqn::EpisodeStats s;
      s.header.stamp = ros::Time(1.0 + i);
      s.agent = "uav0", s.episode = i;
      const int own = i - (i > 4) - (i > 9);  // 1..20 over the policy's episodes
      s.cumulative_reward = rule ? 1000.0 : own;
      s.safe_flight_distance_m = 2 * s.cumulative_reward;
      bag.write("/uav0/episode_stats", s.header.stamp, s);
    }
    uav_dqn::Action a;
    a.episode = 4, a.source = uav_dqn::Action::SOURCE_RANDOM;
    bag.write("/uav1/action", ros::Time(30.0), a);
    uav_dqn::EpisodeStats s;
    s.header.stamp = ros::Time(31.0), s.agent = "uav1", s.episode = 4, s.cumulative_reward = 10.5;
    s.safe_flight_distance_m = 21;
    bag.write("/uav1/episode_stats", s.header.stamp, s);
  }
  const auto [status, out] = run((d / "demo.bag").string() + " --out " + (d / "out").string());
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("2 demonstration episodes (flown by the rule) left out; the figures are the policy's own 21"),
            std::string::npos) << out;
  std::ifstream metrics(d / "out" / (d.filename().string() + "_demo_metrics.csv"));
  std::string header, line;
  std::getline(metrics, header), std::getline(metrics, line);
  // 21 episodes: 1..20 and 10.5; the 5 % trim drops one at each end: R_ave 10.5, R_max 20.
  EXPECT_NE(line.find(",21,0,10.5,21,20,40,"), std::string::npos) << header << "\n" << line;
  // Every episode flown by the rule: that is no training's policy.
  {
    rosbag::Bag bag((d / "rule.bag").string(), rosbag::bagmode::Write);
    uav_dqn::Action a;
    a.episode = 1, a.source = uav_dqn::Action::SOURCE_SCRIPTED;
    bag.write("/uav0/action", ros::Time(1.0), a);
    uav_dqn::EpisodeStats s;
    s.header.stamp = ros::Time(2.0), s.agent = "uav0", s.episode = 1;
    bag.write("/uav0/episode_stats", s.header.stamp, s);
  }
  const auto [rule_status, rule_out] = run((d / "rule.bag").string());
  EXPECT_EQ(rule_status, 1);
  EXPECT_NE(rule_out.find("every finished episode was flown by a rule"), std::string::npos) << rule_out;
  fs::remove_all(d);
}

TEST(BagEval, BadBagsAreClearErrors) {
  const fs::path d = dir();
  EXPECT_NE(run((d / "missing.bag").string()).second.find("no such bag"), std::string::npos);
  {  // a bag without episode stats
    rosbag::Bag bag((d / "empty.bag").string(), rosbag::bagmode::Write);
    uav_dqn::TrainStats t;
    bag.write("/learner/train_stats", ros::Time(1.0), t);
  }
  EXPECT_NE(run((d / "empty.bag").string()).second.find("no uav_dqn/EpisodeStats topic"), std::string::npos);
  writeRun((d / "full.bag").string(), 0.0);
  {  // truncated: the first half of a bag
    std::ifstream in(d / "full.bag", std::ios::binary);
    std::string bytes((std::istreambuf_iterator<char>(in)), {});
    std::ofstream(d / "cut.bag", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  }
  const auto [status, out] = run((d / "cut.bag").string());
  EXPECT_EQ(status, 1);
  EXPECT_NE(out.find("bag_eval: "), std::string::npos) << out;
  EXPECT_NE(out.find("cut.bag"), std::string::npos) << out;
  fs::remove_all(d);
}

namespace {

const std::string kFlightSteps = UAV_DQN_FLIGHT_STEPS;
const std::string kWorldTool = UAV_DQN_WORLD_TOOL;

// Two validation flights of uav0, as evaluate.launch records them: flight 0 decides actions 12
// (level, straight; Q 2) and 3 (climb -12, yaw +10.7; Q 1), then crashes at 0.8 m; flight 1 decides
// action 24 (climb +12, yaw +21.3; Q 3) and reaches its cap. A STALE answer (no observation) is
// in between. Without `complete`, flight 1's last reward is missing (a bag cut short).
void writeFlights(const std::string& path, bool complete = true) {
  rosbag::Bag bag(path, rosbag::bagmode::Write);
  double t = 1;
  auto obs = [&](uint32_t episode, uint32_t step, double x, double distance, float reward, bool crash, uint8_t status) {
    uav_dqn::StepInfo s;
    s.header.stamp = ros::Time(t += 0.1);
    s.episode = episode, s.step = step, s.distance_m = distance, s.status = status;
    s.pose.position.x = status == uav_dqn::StepInfo::STEPPED ? x : 99.0, s.pose.position.z = 2.0;
    s.pose.orientation.z = std::sin(M_PI / 8), s.pose.orientation.w = std::cos(M_PI / 8);  // yaw 45 degrees
    bag.write("/uav0/step_info", s.header.stamp, s);
    if (status != uav_dqn::StepInfo::STEPPED || (!complete && episode == 2 && step == 1)) return;
    uav_dqn::StepReward r;
    r.header.stamp = s.header.stamp;
    r.episode = episode, r.step = step, r.reward = reward, r.depth_score = crash ? 0.05f : reward, r.crash = crash;
    bag.write("/uav0/reward", r.header.stamp, r);
  };
  auto act = [&](uint32_t episode, uint32_t step, uint16_t index, float q) {
    uav_dqn::Action a;
    a.header.stamp = ros::Time(t);
    a.episode = episode, a.step = step, a.index = index, a.source = uav_dqn::Action::SOURCE_GREEDY, a.q_value = q;
    bag.write("/uav0/action", a.header.stamp, a);
  };
  auto end = [&](uint32_t episode, uint32_t steps, double distance, uint8_t reason) {
    uav_dqn::EpisodeStats e;
    e.header.stamp = ros::Time(t);
    e.agent = "uav0", e.episode = episode, e.steps = steps, e.safe_flight_distance_m = distance, e.end_reason = reason;
    bag.write("/uav0/episode_stats", e.header.stamp, e);
  };
  const uint8_t ok = uav_dqn::StepInfo::STEPPED;
  obs(1, 0, 0.0, 0.0, 0.5f, false, ok), act(1, 0, 12, 2.0f);
  obs(1, 1, 0.4, 0.4, 0.5f, false, ok), act(1, 1, 3, 1.0f);
  obs(1, 2, 0.8, 0.8, -1.0f, true, ok), end(1, 2, 0.8, uav_dqn::EpisodeStats::END_CRASH);
  obs(2, 0, 5.0, 0.0, 0.5f, false, ok), act(2, 0, 24, 3.0f);
  obs(2, 0, 0.0, 0.0, 0.0f, false, uav_dqn::StepInfo::STALE);
  obs(2, 1, 5.4, 0.4, 0.5f, false, ok), end(2, 1, 0.4, uav_dqn::EpisodeStats::END_DISTANCE);
}

}  // namespace

// world_tool's images (topview, snapshot) go through the plots' encoder, whole or not at all: the
// file is exactly what pngBytes makes of its pixels (imwrite's default made up to 6.6x the bytes).
TEST(WorldTool, ImagesAreThePlotsPngsWrittenWhole) {
  const fs::path d = dir();
  const std::string png = (d / "top.png").string();
  const auto [status, out] = run("topview corridor:17 " + png, kWorldTool);
  ASSERT_EQ(status, 0) << out;
  const cv::Mat top = cv::imread(png, cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(top.empty()) << png << " is not a readable PNG";
  EXPECT_TRUE(fileText(png) == pngBytes(top)) << "not pngBytes' encoding";
  fs::create_directories(d / "taken.png");  // a directory where the image should go: nothing written
  const auto [bad_status, bad] = run("topview corridor:17 " + (d / "taken.png").string(), kWorldTool);
  EXPECT_NE(bad_status, 0) << bad;
  EXPECT_NE(bad.find("taken.png: cannot write"), std::string::npos) << bad;
  EXPECT_FALSE(fs::exists(d / "taken.png.tmp"));
}

// flight_steps: one row per observation of every flight, joined from step_info, reward and action
// (a STALE answer left out), in flight order; the top view written; bad bags are clear errors.
TEST(FlightSteps, RowsJoinTheTopicsOfEachStep) {
  const fs::path d = dir() / "flights";
  fs::create_directories(d);
  writeFlights((d / "flights_0.bag").string());
  const auto [status, out] = run(d.string() + " --label tuned", kFlightSteps);
  ASSERT_EQ(status, 0) << out;
  EXPECT_NE(out.find("2 flights of tuned"), std::string::npos) << out;
  EXPECT_EQ(fileText(d / "steps.csv"),
            "flight,agent,episode,step,x_m,y_m,z_m,yaw_deg,distance_m,reward,depth_score,crash,collision,action,source,"
            "q_value,end_reason\n"
            "0,uav0,1,0,0,0,2,45,0,0.5,0.5,0,0,12,1,2,\n"
            "0,uav0,1,1,0.4,0,2,45,0.4,0.5,0.5,0,0,3,1,1,\n"
            "0,uav0,1,2,0.8,0,2,45,0.8,-1,0.05,1,0,-1,-1,nan,crash\n"
            "1,uav0,2,0,5,0,2,45,0,0.5,0.5,0,0,24,1,3,\n"
            "1,uav0,2,1,5.4,0,2,45,0.4,0.5,0.5,0,0,-1,-1,nan,distance cap\n");
  const cv::Mat top = cv::imread((d / "trajectories.png").string());
  EXPECT_FALSE(top.empty());
  // flight_ends.py on those steps: the ends, the altitude, what the central window saw at the end.
  const std::string ends = "/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/flight_ends.py";
  const auto [ends_status, summary] = run("tuned=" + (d / "steps.csv").string() + " --high-m 1.5", ends);
  ASSERT_EQ(ends_status, 0) << summary;
  EXPECT_NE(summary.find("- 2 flights: 1 crash, 1 distance cap"), std::string::npos) << summary;
  EXPECT_NE(summary.find("altitude: mean 2.00 m over 5 observations, 100.0 % above 1.5 m"), std::string::npos) << summary;
  EXPECT_NE(summary.find("1 early ends: 1 with the obstacle ahead in view"), std::string::npos) << summary;
  EXPECT_NE(summary.find("| (1.0, 0.0) | 1 | 2.00 m | 1 / 0 | 0.050 |"), std::string::npos) << summary;
  EXPECT_NE(run((d / "steps.csv").string(), ends).first, 0) << "a steps file without NAME= was taken";
  EXPECT_NE(run("x=" + (d / "none.csv").string(), ends).second.find("none.csv"), std::string::npos);
  // Over a world: its walls under the flights; a world that is none is a clear error, nothing written.
  const auto [map_status, map_out] = run(d.string() + " --out " + (d / "map").string() + " --world long_corridor", kFlightSteps);
  EXPECT_EQ(map_status, 0) << map_out;
  const cv::Mat with_map = cv::imread((d / "map/trajectories.png").string());
  ASSERT_FALSE(with_map.empty());
  auto grey = [](const cv::Mat& img) {  // pixels of the backdrop's colour
    cv::Mat mask;
    cv::inRange(img, cv::Scalar(190, 190, 190), cv::Scalar(190, 190, 190), mask);
    return cv::countNonZero(mask);
  };
  // The corridor's walls; without --world only a few anti-aliased text pixels share the colour.
  EXPECT_GT(grey(with_map), grey(top) + 1000);
  const auto [bad_status, bad_world] = run(d.string() + " --out " + (d / "none_world").string() + " --world nowhere", kFlightSteps);
  EXPECT_EQ(bad_status, 1);
  EXPECT_NE(bad_world.find("--world nowhere: "), std::string::npos) << bad_world;
  EXPECT_FALSE(fs::exists(d / "none_world"));
  // Bad input: no bag, a bag without the step topics, a bag cut short, a bag that is none.
  EXPECT_NE(run((d / "none").string(), kFlightSteps).second.find("no such bag"), std::string::npos);
  {
    rosbag::Bag bag((d / "stats_only.bag").string(), rosbag::bagmode::Write);
    bag.write("/uav0/episode_stats", ros::Time(1.0), uav_dqn::EpisodeStats());
  }
  EXPECT_NE(run((d / "stats_only.bag").string(), kFlightSteps).second.find("no uav_dqn/StepInfo topic"),
            std::string::npos);
  writeFlights((d / "cut.bag").string(), false);
  const auto [cut_status, cut] = run((d / "cut.bag").string() + " --out " + (d / "cut").string(), kFlightSteps);
  EXPECT_EQ(cut_status, 1);
  EXPECT_NE(cut.find("flight 1 (uav0, episode 2) has no reward for step 1 of its 1"), std::string::npos) << cut;
  EXPECT_FALSE(fs::exists(d / "cut/steps.csv"));
  std::ofstream(d / "junk.bag") << "not a bag";
  EXPECT_NE(run((d / "junk.bag").string(), kFlightSteps).second.find("cannot read the bag"), std::string::npos);
  EXPECT_EQ(run("", kFlightSteps).first, 2);
  fs::remove_all(d.parent_path());
}

// The report's behaviour section from flight_steps' files: action shares on the sim's grid, Q
// against the discounted return that followed (crashed flights), how flights ended.
TEST(Report, BehaviourFromTheFlightsSteps) {
  const fs::path d = dir() / "repro";
  const fs::path seed0 = d / "runs/w/tuned/seed0/flights", reactive = d / "reference/w/reactive";
  // The same flights again as those in the unseen world: labelled "tuned (trained on w)" there.
  const fs::path unseen = d / "runs/w/tuned/seed0/unseen_flights", unseen_reactive = d / "reference/unseen/reactive";
  fs::create_directories(d);
  std::ofstream(d / "settings.txt") << "iterations=1000\nflights=2\ndistance_cap_m=50\nagents=1\nunseen_world=random:7\n";
  const std::string flights_csv =
      "flight,agent,episode,steps,safe_flight_distance_m,time_per_metre_s,cumulative_reward,end_reason\n"
      "0,uav0,1,2,0.8,0.01,0,crash\n1,uav0,2,1,0.4,0.01,0.5,distance cap\n";
  writeFlights((d / "flights_0.bag").string());
  for (const fs::path& p : {seed0, reactive, unseen, unseen_reactive}) {
    fs::create_directories(p);
    std::ofstream(p / "flights.csv") << flights_csv;
    ASSERT_EQ(run((d / "flights_0.bag").string() + " --out " + p.string(), kFlightSteps).first, 0);
  }
  ASSERT_EQ(std::system(("/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/report.py " + d.string()).c_str()), 0);
  const std::string report = fileText(d / "report.md");
  // Actions 12 (climb 0, yaw 0), 3 (climb -12, yaw +10.7), 24 (climb +12, yaw +21.3); the tie goes to the lowest.
  EXPECT_NE(report.find("| tuned | 3 | 0 % | 33 % | 67 % | 33 % | 33 % | 33 % | yaw +10.7°, climb -12° (33 %) |"),
            std::string::npos) << report;
  // Flight 0: returns after its decisions -1 and 0.5 - 0.99 = -0.49; Q 2 and 1: errors 2.49 and 2;
  // Q at the first decisions 2 and 3: 2.5 +- 12.706 * 0.5. The discount is the tuned preset's (0.99).
  EXPECT_NE(report.find("| tuned | 0.99 | 2.50 ± 6.35 (n=2) | -0.49 (n=1) | 2.25 ± 3.11 (n=2) | n/a | 1.50 ± 6.35 (n=2) |"),
            std::string::npos) << report;
  EXPECT_NE(report.find("| tuned (trained on w) | 0.99 | 2.50 ± 6.35 (n=2) | -0.49 (n=1) |"), std::string::npos) << report;
  EXPECT_NE(report.find("| reactive | 2 | 1 | 0 | 1 | 0 | 0.80 (n=1) | 0.500 (n=1) |"), std::string::npos) << report;
  EXPECT_NE(report.find("](runs/w/tuned/seed0/flights/trajectories.png)"), std::string::npos) << report;
  fs::remove_all(d.parent_path());
}

// The reproduction report from known pieces: means with Student-t intervals across seeds, the
// improvement in percent, success rates, and verdicts from paired differences on the same starts
// only (one seed: across its flights; fewer than 50 flights: undecided).
TEST(Report, TablesIntervalsAndVerdicts) {
  const fs::path d = dir() / "repro";
  fs::create_directories(d);
  std::ofstream(d / "settings.txt") << "iterations=1000\nflights=50\ndistance_cap_m=50\nagents=1\nunseen_world=none\n";
  const char* header = "flight,agent,episode,steps,safe_flight_distance_m,time_per_metre_s,cumulative_reward,end_reason\n";
  // 50 flights each; flight i of every policy starts at the same draw, and odd starts allow 10 m
  // more to everyone: unpaired, every interval would hold that spread; paired, it cancels.
  auto write = [&](const fs::path& dir, double base, bool success_on_flight_1) {
    fs::create_directories(dir);
    std::ofstream f(dir / "flights.csv");
    f << header;
    for (int i = 0; i < 50; ++i)
      f << i << ",uav0," << i + 1 << ",10," << base + 10 * (i % 2) << ",0.01,1,"
        << (success_on_flight_1 && i == 1 ? "distance cap" : "crash") << "\n";
  };
  // Per seed, against the reactive rule's 6 (+10): traditional -5, -2, +1 (mean -2, sd 3); improved +6
  // with one success per seed; tuned one seed, +2.
  for (const auto& [algo, base] : {std::pair<std::string, double>{"traditional", 1.0}, {"improved", 2.0}, {"tuned", 3.0}})
    for (int seed = 0; seed < (algo == "tuned" ? 1 : 3); ++seed) {
      fs::create_directories(d / "metrics/w" / algo);
      std::ofstream(d / "metrics/w" / algo / ("seed" + std::to_string(seed) + "_metrics.csv"))
          << "bag,episodes,stable_from,r_ave,d_ave_m,r_max,d_max_m,peak_memory_bytes,greedy_probability\nx,10,0,"
          << base + seed << ",5,9,20,100,0.5\n";
      const double flown = algo == "traditional" ? 1.0 + 3 * seed : algo == "improved" ? 12.0 : 8.0;
      write(d / "runs/w" / algo / ("seed" + std::to_string(seed)) / "flights", flown, algo == "improved");
    }
  write(d / "reference/w/reactive", 6.0, false);
  fs::create_directories(d / "reference/w/reactive");
  // A training still running: its run directory, no metrics and no flights yet, so no column.
  fs::create_directories(d / "runs/w/plus_lstm/seed0");
  // A world where improved has one seed and traditional two: their first seeds paired flight by
  // flight (+1 m on every start), and the interval said to leave out the variation between seeds.
  write(d / "runs/u/traditional/seed0/flights", 1.0, false);
  write(d / "runs/u/traditional/seed1/flights", 4.0, false);
  write(d / "runs/u/improved/seed0/flights", 2.0, false);
  // A world whose only training is still running: a line that says so, no empty table.
  fs::create_directories(d / "runs/v/improved/seed0");
  // world_tool starts: the first start reaches 30 m, the second has no end (the 50 m cap): 40 m at most.
  std::ofstream(d / "reference/w/starts.csv") << "flight,x_m,y_m,z_m,yaw_deg,reach_m\n0,1,2,1.5,0,30\n1,5,2,1.5,90,0\n";
  // bag_eval's figures: traditional's seed 0 has none (imported without bags), so its seed 1's are shown.
  for (const char* png : {"traditional/seed1_distance.png", "traditional/seed2_reward.png", "tuned/seed0_distance.png",
                          "tuned/seed0_memory.png"})
    std::ofstream(d / "metrics/w" / png) << "png";
  // A training stopped and resumed (two rows of seed 0), two flight sets, on two machines.
  std::ofstream(d / "timings.csv") << "phase,world,policy,seed,milliseconds,machine\ntrain,w,tuned,0,1000,CPU A\n"
                                      "train,w,tuned,0,2000,CPU A\ntrain,w,tuned,1,5000,CPU B\nfly,w,tuned,-,500,CPU A\n"
                                      "fly,w,tuned,-,700,CPU A\n";
  const std::string cmd = "/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/report.py " + d.string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  std::ifstream f(d / "report.md");
  const std::string report((std::istreambuf_iterator<char>(f)), {});
  // R_ave: 1, 2, 3 -> mean 2, sd 1, t(2) = 4.303 -> half-width 4.303 / sqrt(3) = 2.484; improved 3: +50 %.
  EXPECT_NE(report.find("| R_ave | 2.000 ± 2.484 (n=3) | 3.000 ± 2.484 (n=3) | 3.000 (n=1) | +50.0 % | +50.0 % |"),
            std::string::npos) << report;
  EXPECT_NE(report.find("| metric | traditional | improved | tuned | improved vs traditional | tuned vs traditional |\n"),
            std::string::npos) << report;
  EXPECT_NE(report.find("| greedy probability | 0.500 ± 0.000 (n=3) |"), std::string::npos) << report;
  EXPECT_NE(report.find("- improved - traditional flight distance: +1.00 ± 0.00 m (paired over the 50 flights of the "
                        "first seed of each; improved has one seed, so the variation from seed to seed is not in this "
                        "interval): **beats**."),
            std::string::npos) << report;
  // No commands.txt here: nothing to point to, no Commands section.
  EXPECT_NE(report.find("## v\n\n### Validation flights (Tables 4-5)\n\nNo validation flights yet: none of the trainings "
                        "that fly here has finished.\n\n## w\n"),
            std::string::npos) << report;
  EXPECT_EQ(report.find("Commands"), std::string::npos) << report;
  // 6 and 16 alternating: sd 5.0508 (n - 1), t(0.975; 49) = 2.0096: 2.0096 x 5.0508 / sqrt(50) = 1.44.
  EXPECT_NE(report.find("| reactive (reference) | - | 11.00 ± 1.44 (n=50) | 0/50 (0 %) |"), std::string::npos) << report;
  // improved's three seeds fly the same (12 and 22 alternating): no seed-to-seed spread, but the
  // starts' is there: MS_start = 3 x 25.51, Var = 76.53 / 150 = 0.5102 with 49 df (Satterthwaite):
  // +- 2.0096 x 0.7143 = 1.44 over the 50 shared starts; pooled over 150 flights t(149) x 5.0168 / sqrt(150) = 0.81.
  EXPECT_NE(report.find("| improved | 3 | 17.00 ± 1.44 (n=50) | 3/150 (2 %) | 17.00 ± 0.81 (n=150) | 0.0100 ± 0.0000 (n=150) | "
                        "seed0 17.00 (1/50), seed1 17.00 (1/50), seed2 17.00 (1/50) |"), std::string::npos)
      << report;
  // Across seeds and starts: -5, -2, +1 on every start -> MS_seed = 450, nothing from the starts:
  // -2 +- 4.303 x sqrt(450 / 150) = 7.45: no difference shown. The ratio 1 - 2/11 with the reactive
  // mean's error: Var = 3/121 + 4 x 0.5102/11^4, +- 4.303 x 0.1579 -> [0.14, 1.50].
  EXPECT_NE(report.find("- traditional: 9.00 m against the reactive policy's 11.00 m, success 0/150 against 0/50; paired "
                        "difference -2.00 ± 7.45 m (95 %, across 3 seeds and their 50 shared starts, 2.0 df), 0.82x the "
                        "reactive rule [0.14, 1.50]: **undecided (no difference shown: within -9.45 .. +5.45 m)**. Goal "
                        "(1.5x, interval above 1.0x, more successes): not met."),
            std::string::npos) << report;
  // +6 on every start of every seed: no spread in the difference; the ratio 17/11 still carries the
  // reactive mean's error: +- 4.303 x 6 x 0.7143 / 121 = 0.152 -> [1.39, 1.70].
  EXPECT_NE(report.find("- improved: 17.00 m against the reactive policy's 11.00 m, success 3/150 against 0/50; paired "
                        "difference +6.00 ± 0.00 m (95 %, across 3 seeds and their 50 shared starts, 2.0 df), 1.55x the "
                        "reactive rule [1.39, 1.70]: **beats**. Goal (1.5x, interval above 1.0x, more successes): met."),
            std::string::npos) << report;
  // One seed: paired over its flights. Unpaired, 13.00 +- 1.40 and 11.00 +- 1.40 overlap; paired, +2
  // on every start.
  EXPECT_NE(report.find("- tuned: 13.00 m against the reactive policy's 11.00 m, success 0/50 against 0/50; paired "
                        "difference +2.00 ± 0.00 m (95 %, across the 50 paired flights of one seed), 1.18x the reactive "
                        "rule [1.16, 1.21]: **beats**. Goal (1.5x, interval above 1.0x, more successes): not met."),
            std::string::npos) << report;
  // Each algorithm's mean with its wider interval (traditional: seeds, Var 3 with 2 df; improved:
  // starts, 0.5102 with 49 df), the variances added: 3.5102 with Satterthwaite's 2.73 df ->
  // +8 +- t(0.975; 2.73) x 1.8736 = 6.30.
  EXPECT_NE(report.find("- improved - traditional flight distance: +8.00 ± 6.30 m (95 % interval across 3 and 3 seeds and "
                        "their shared starts, 2.7 df): **beats**."), std::string::npos) << report;
  EXPECT_NE(report.find("What the starts allow: a policy that never crashes flies 40.00 m on average from these 2 starts "
                        "(min(50 m, the world's reach from each), every flight a success); of that, the mean flight "
                        "distance is: traditional 22 %, improved 42 %, tuned 32 %, reactive 28 %."),
            std::string::npos) << report;
  EXPECT_NE(report.find("| train | w | tuned | CPU A | 1 | 3 | 3.0 |\n| train | w | tuned | CPU B | 1 | 5 | 5.0 |"),
            std::string::npos) << report;
  EXPECT_NE(report.find("| fly | w | tuned | CPU A | 2 | 1 | 0.6 |"), std::string::npos) << report;
  EXPECT_NE(report.find("### Plots (per algorithm, one seed each)\n\n"
                        "![traditional, seed 1: distance](metrics/w/traditional/seed1_distance.png)\n"
                        "![tuned, seed 0: distance](metrics/w/tuned/seed0_distance.png)\n"
                        "![tuned, seed 0: memory](metrics/w/tuned/seed0_memory.png)\n\n"), std::string::npos)
      << report;
  // With the calls recorded, the line points to them and they close the report.
  std::ofstream(d / "commands.txt") << "2026-12-15T19:48:00Z abc1234 bash scripts/reproduce.sh (a call)\n";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  const std::string with_commands = fileText(d / "report.md");
  EXPECT_NE(with_commands.find("none of the trainings that fly here has finished (see Commands).\n\n## w\n"),
            std::string::npos) << with_commands;
  EXPECT_NE(with_commands.find("\n## Commands\n\nUTC time, commit, command line; in parentheses what became of the "
                               "call.\n\n```\n2026-12-15T19:48:00Z abc1234 bash scripts/reproduce.sh (a call)\n```\n"),
            std::string::npos) << with_commands;
  EXPECT_NE(std::system(("/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/report.py /nonexistent 2>/dev/null").c_str()), 0);
  fs::remove_all(d);
}

// experiment.py reproduce --from: a new reproduction starts from a committed results folder; the seeds it
// holds are kept (nothing trained or flown again here: every piece is there) and reported, a
// results folder made with other settings or a folder that is none are refused.
TEST(Report, ReproduceFromResultsKeepsTheirSeeds) {
  const fs::path d = dir();
  const fs::path from = d / "results";
  const std::string settings =
      "iterations=1000\nflights=2\ndistance_cap_m=100\nagents=1\nunseen_world=none\nunseen_looks=yes\ncamera=pedra\n"
      "appearance=randomized\nprecision=float32\n";
  fs::create_directories(from);
  std::ofstream(from / "settings.txt") << settings;
  std::ofstream(from / "commands.txt") << "2026-12-15T19:48:00Z abc1234 bash scripts/reproduce.sh (the first session)\n";
  const char* header = "flight,agent,episode,steps,safe_flight_distance_m,time_per_metre_s,cumulative_reward,end_reason\n";
  auto flights = [&](const fs::path& p, double m) {
    fs::create_directories(p);
    std::ofstream(p / "flights.csv") << header << "0,uav0,1,10," << m << ",0.01,1,crash\n1,uav0,2,10," << m + 2
                                     << ",0.01,1,distance cap\n";
  };
  for (int seed : {0, 1}) {
    const fs::path run = from / "runs/long_corridor/tuned" / ("seed" + std::to_string(seed));
    flights(run / "flights", 30 + 10 * seed);
    flights(run / "unseen_looks_flights", 20);
    fs::create_directories(from / "metrics/long_corridor/tuned");
    std::ofstream(from / "metrics/long_corridor/tuned" / ("seed" + std::to_string(seed) + "_metrics.csv"))
        << "bag,episodes,stable_from,r_ave,d_ave_m,r_max,d_max_m,peak_memory_bytes,greedy_probability\nx,10,0,"
        << 2 + seed << ",5,9,20,100,0.5\n";
  }
  for (const std::string policy : {"random", "reactive"}) {
    flights(from / "reference/long_corridor" / policy, 5);
    flights(from / "reference/unseen_looks/long_corridor" / policy, 4);
  }
  fs::create_directories(from / "policy");
  std::ofstream(from / "policy/policy.pt") << "not copied";
  const std::string script = "/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/experiment.py reproduce";
  const std::string settings_args = " --iterations 1000 --flights 2 --worlds long_corridor --algorithms tuned "
                                    "--unseen-world none";
  const std::string common = settings_args + " --from " + from.string();
  const std::string out = (d / "out").string(), log = (d / "log.txt").string();
  // Folders relative to where it is called, as the README's command gives them.
  ASSERT_EQ(std::system(("cd " + d.string() + " && " + script + settings_args +
                         " --from results --seeds '0 1' --out out --results res > " + log + " 2>&1").c_str()),
            0)
      << fileText(log);
  EXPECT_EQ(fileText(log).find("cp:"), std::string::npos) << fileText(log);
  EXPECT_NE(fileText(log).find("== tuned on long_corridor, seed 1: kept as imported from "), std::string::npos) << fileText(log);
  // Called through catkin_ws/src/uav_dqn, the script finds the repository's workspace (no setup run).
  EXPECT_EQ(fileText(log).find("[setup]"), std::string::npos) << fileText(log);
  const std::string report = fileText(d / "out/report.md");
  // Two seeds (means 31 and 41 m): an interval across seeds, 2 of 4 flights successes.
  EXPECT_NE(report.find("| tuned | 2 | 36.00 ± 63.53 (n=2) | 2/4 (50 %) |"), std::string::npos) << report;
  // The commands close the report, after the tables and the wall time.
  const size_t first_line = report.find("abc1234 bash scripts/reproduce.sh (the first session)");
  EXPECT_NE(first_line, std::string::npos) << report;
  EXPECT_GT(first_line, report.find("\n## Commands\n")) << report;
  EXPECT_GT(report.find("\n## Commands\n"), report.find("\n## Wall time\n")) << report;
  // Two flights a seed decide nothing, whatever the interval says.
  EXPECT_NE(report.find("**undecided (2 paired flights per seed; a verdict needs 50)**"), std::string::npos) << report;
  // This call's line names every option that shaped it, the folders absolute.
  EXPECT_NE(report.find(" --agents 1 --jobs 1 --torch-threads 2 --precision float32 --from " + from.string() + " --out " + out +
                        " --results " + (d / "res").string() + "\n"),
            std::string::npos)
      << report;
  EXPECT_TRUE(fs::exists(d / "res/runs/long_corridor/tuned/seed1/flights/flights.csv"));
  EXPECT_FALSE(fs::exists(d / "out/policy"));
  // A call beside another on the same OUT waits for the other's flights and report: with the lock
  // held here it says so and is still waiting, short of its report, when timeout ends it (124); once
  // the lock is free it goes through.
  const std::string again = script + settings_args + " --seeds '0 1' --out " + out + " > " + log + " 2>&1";
  EXPECT_EQ(std::system(("flock " + out + "/.flights.lock timeout 5 " + again).c_str()) >> 8, 124) << fileText(log);
  EXPECT_NE(fileText(log).find("== waiting for another call on " + out + " to end its flights and report"),
            std::string::npos) << fileText(log);
  EXPECT_EQ(fileText(log).find("report: "), std::string::npos) << fileText(log);
  EXPECT_EQ(std::system(again.c_str()), 0) << fileText(log);
  // Other settings, an OUT that holds a reproduction, a folder that is not a results folder: refused.
  EXPECT_NE(std::system((script + common + " --seeds 0 --flights 3 --out " + (d / "o2").string() + " > " + log + " 2>&1").c_str()), 0);
  EXPECT_NE(fileText(log).find("was made with other settings"), std::string::npos) << fileText(log);
  EXPECT_NE(std::system((script + common + " --seeds 0 --out " + out + " > " + log + " 2>&1").c_str()), 0);
  EXPECT_NE(fileText(log).find("but " + out + " holds one"), std::string::npos) << fileText(log);
  EXPECT_NE(std::system((script + " --from " + (d / "none").string() + " --out " + (d / "o3").string() + " > " + log +
                         " 2>&1").c_str()),
            0);
  EXPECT_NE(fileText(log).find("holds no settings.txt"), std::string::npos) << fileText(log);
  fs::remove_all(d);
}

// The paper's figures beside ours, for a world the paper flew: improved against traditional in
// percent (Tables 2-3) and the validation distances (Tables 4-5), computed here by hand.
TEST(Report, ThePapersFiguresBesideOurs) {
  const fs::path d = dir() / "repro";
  fs::create_directories(d);
  std::ofstream(d / "settings.txt") << "iterations=1000\nflights=2\ndistance_cap_m=50\nagents=1\nunseen_world=none\n";
  const char* header = "flight,agent,episode,steps,safe_flight_distance_m,time_per_metre_s,cumulative_reward,end_reason\n";
  for (const auto& [algo, r_ave, flown] : {std::tuple<std::string, double, double>{"traditional", 2.0, 10.0},
                                           {"improved", 3.0, 15.0}}) {
    fs::create_directories(d / "metrics/long_corridor" / algo);
    std::ofstream(d / "metrics/long_corridor" / algo / "seed0_metrics.csv")
        << "bag,episodes,stable_from,r_ave,d_ave_m,r_max,d_max_m,peak_memory_bytes,greedy_probability\nx,10,0," << r_ave
        << ",4,8,20,100,0.5\n";
    const fs::path flights = d / "runs/long_corridor" / algo / "seed0/flights";
    fs::create_directories(flights);
    std::ofstream(flights / "flights.csv") << header << "0,uav0,1,10," << flown << ",0.02,1,crash\n1,uav0,2,10," << flown
                                           << ",0.02,1,crash\n";
  }
  ASSERT_EQ(std::system(("/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/report.py " + d.string()).c_str()), 0);
  const std::string report = fileText(d / "report.md");
  // R_ave 3 against 2: +50 %, beside the paper's +22.88 %; flights 15 against 10 m: +50 %.
  EXPECT_NE(report.find("| R_ave (Tables 2-3) | +22.88 % | +50.0 % | 3.00 (n=1) | 2.00 (n=1) |"), std::string::npos) << report;
  EXPECT_NE(report.find("| validation flight distance (Tables 4-5) | 72.8 m against 42.75 m (+70.3 %) | +50.0 % | "
                        "15.00 ± 0.00 (n=2) m | 10.00 ± 0.00 (n=2) m |"),
            std::string::npos) << report;
  EXPECT_NE(report.find("- budget: here 1,000 iterations per training"), std::string::npos) << report;
  fs::remove_all(d.parent_path());
}
