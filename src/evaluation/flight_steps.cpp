// flight_steps: what each validation flight did, step by step, read back from its bag, so that a
// report can say why a policy flies as far as it does (which actions it takes, what it expects, where
// it crashes).
//   rosrun uav_dqn flight_steps FLIGHTS [--out DIR] [--label NAME] [--world WORLD [--worlds DIR]]
// FLIGHTS: an evaluation's directory (its flights_0.bag) or a bag. The bag needs, per agent NS,
// /NS/step_info, /NS/reward, /NS/action and /NS/episode_stats (evaluate.launch records them).
// Writes DIR (default: the bag's directory):
//   steps.csv        one row per observation of every finished flight, in flight order:
//                    flight,agent,episode,step,x_m,y_m,z_m,yaw_deg,distance_m,reward,depth_score,crash,
//                    collision,action,source,q_value,end_reason
//                    reward and depth_score: this observation's (StepReward); action, source, q_value:
//                    what the policy did at it (-1, -1 and NaN at a flight's last observation; q_value
//                    NaN for a policy without Q-values); end_reason on the last row of a flight only.
//   trajectories.png the flights seen from above (x, y in the world frame), crashes marked with x;
//                    with --world (as evaluate.launch's world:=, e.g. long_corridor or random:7), over
//                    the world's occupied cells at the flights' median height.
// Flight i is the i-th EpisodeStats in the bag, as in flight_report's flights.csv.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "common/atomic_file.h"
#include "evaluation/bag_read.h"
#include "evaluation/episode_record.h"
#include "evaluation/plot.h"
#include "sim/world.h"
#include "uav_dqn/Action.h"
#include "uav_dqn/EpisodeStats.h"
#include "uav_dqn/StepInfo.h"
#include "uav_dqn/StepReward.h"

namespace fs = std::filesystem;
using namespace uav_dqn::evaluation;

namespace {

using Key = std::tuple<std::string, uint32_t, uint32_t>;  // agent, episode, step

struct Flight {
  uav_dqn::EpisodeStats stats;
  std::vector<double> x, y, z;
};

struct Bag {
  std::map<Key, uav_dqn::StepInfo> observations;  // STEPPED only
  std::map<Key, uav_dqn::StepReward> rewards;
  std::map<Key, uav_dqn::Action> actions;
  std::vector<uav_dqn::EpisodeStats> ends;
};

Bag read(const std::string& path) {
  Bag b;
  forEachMessage(path, {"uav_dqn/StepInfo", "uav_dqn/StepReward", "uav_dqn/Action", "uav_dqn/EpisodeStats"},
                 "record step_info, reward, action and episode_stats, as evaluate.launch does",
                 [&](const rosbag::MessageInstance& m) {
                   const std::string agent = agentOf(m.getTopic());
                   if (auto s = m.instantiate<uav_dqn::StepInfo>()) {
                     if (s->status == uav_dqn::StepInfo::STEPPED) b.observations[{agent, s->episode, s->step}] = *s;
                   } else if (auto r = m.instantiate<uav_dqn::StepReward>()) {
                     b.rewards[{agent, r->episode, r->step}] = *r;
                   } else if (auto a = m.instantiate<uav_dqn::Action>()) {
                     b.actions[{agent, a->episode, a->step}] = *a;
                   } else if (auto e = m.instantiate<uav_dqn::EpisodeStats>()) {
                     b.ends.push_back(*e);
                   }
                 });
  if (b.ends.empty()) throw std::runtime_error(path + ": the bag holds no finished flight (EpisodeStats)");
  return b;
}

double yawDeg(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z)) * 180.0 / M_PI;
}

// The rows of steps.csv; the flights' top-view paths into `flights`.
std::string stepsCsv(const Bag& b, const std::string& path, std::vector<Flight>& flights) {
  std::ostringstream csv;
  csv.precision(7);
  csv << "flight,agent,episode,step,x_m,y_m,z_m,yaw_deg,distance_m,reward,depth_score,crash,collision,action,source,"
         "q_value,end_reason\n";
  for (size_t i = 0; i < b.ends.size(); ++i) {
    const uav_dqn::EpisodeStats& e = b.ends[i];
    Flight f{e, {}, {}, {}};
    for (uint32_t step = 0; step <= e.steps; ++step) {
      const Key k{e.agent, e.episode, step};
      const auto o = b.observations.find(k);
      const auto r = b.rewards.find(k);
      if (o == b.observations.end() || r == b.rewards.end())
        throw std::runtime_error(path + ": flight " + std::to_string(i) + " (" + e.agent + ", episode " +
                                 std::to_string(e.episode) + ") has no " + (o == b.observations.end() ? "step_info" : "reward") +
                                 " for step " + std::to_string(step) + " of its " + std::to_string(e.steps) +
                                 " (was the bag cut short?)");
      const bool last = step == e.steps;
      const auto a = last ? b.actions.end() : b.actions.find(k);
      if (!last && a == b.actions.end())
        throw std::runtime_error(path + ": flight " + std::to_string(i) + " has no action for step " + std::to_string(step));
      const geometry_msgs::Pose& p = o->second.pose;
      csv << i << ',' << e.agent << ',' << e.episode << ',' << step << ',' << p.position.x << ',' << p.position.y << ','
          << p.position.z << ',' << yawDeg(p.orientation) << ',' << o->second.distance_m << ',' << r->second.reward << ','
          << r->second.depth_score << ',' << int(r->second.crash) << ',' << int(o->second.collision || r->second.collision)
          << ',';
      if (last) csv << "-1,-1,nan," << endReasonName(e.end_reason) << '\n';
      else csv << a->second.index << ',' << int(a->second.source) << ',' << a->second.q_value << ",\n";
      f.x.push_back(p.position.x), f.y.push_back(p.position.y), f.z.push_back(p.position.z);
    }
    flights.push_back(std::move(f));
  }
  return csv.str();
}

// The world's occupied cells in the horizontal plane at height z (a scan's unknown space as it flies:
// occupied unless loaded otherwise), one cell per voxel over the world's bounds.
Backdrop worldSlice(const uav_dqn::sim::World& w, double z) {
  const double res = w.tree->getResolution();
  const Eigen::Vector3d lo = w.bounds.min(), hi = w.bounds.max();
  Backdrop b;
  b.x0 = lo.x(), b.y0 = lo.y(), b.cell = res;
  b.cells = cv::Mat::zeros(static_cast<int>(std::ceil((hi.y() - lo.y()) / res)),
                           static_cast<int>(std::ceil((hi.x() - lo.x()) / res)), CV_8UC1);
  for (int r = 0; r < b.cells.rows; ++r)
    for (int c = 0; c < b.cells.cols; ++c) {
      const octomap::ColorOcTreeNode* n = w.tree->search(lo.x() + (c + 0.5) * res, lo.y() + (r + 0.5) * res, z);
      b.cells.at<uint8_t>(r, c) = (n ? w.tree->isNodeOccupied(n) : w.unknown_is_occupied) ? 255 : 0;
    }
  return b;
}

double medianHeight(const std::vector<Flight>& flights) {
  std::vector<double> z;
  for (const Flight& f : flights) z.insert(z.end(), f.z.begin(), f.z.end());
  if (z.empty()) return 0;
  std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
  return z[z.size() / 2];
}

cv::Mat trajectories(const std::vector<Flight>& flights, const std::string& label, const Backdrop* map,
                     double map_z) {
  char key[120] = "x (m)    (x: crash or collision)";
  if (map) std::snprintf(key, sizeof key, "x (m)    (grey: occupied at z %.1f m; x: crash or collision)", map_z);
  LinePlot plot(label + ": validation flights from above", key, "y (m)");
  if (map) plot.setBackdrop(*map);
  double span = 0;
  for (const Flight& f : flights)
    for (size_t k = 0; k < f.x.size(); ++k) span = std::max({span, std::abs(f.x[k] - f.x[0]), std::abs(f.y[k] - f.y[0])});
  const double d = std::max(0.2, 0.01 * span);  // the crash mark's half-size
  for (size_t i = 0; i < flights.size(); ++i) {
    const Flight& f = flights[i];
    char name[120];
    std::snprintf(name, sizeof name, "%zu: %.1f m, %s", i, f.stats.safe_flight_distance_m, endReasonName(f.stats.end_reason));
    const cv::Scalar c = paletteColour(i);
    plot.add({name, f.x, f.y, c, 2});
    const bool crashed = f.stats.end_reason == uav_dqn::EpisodeStats::END_CRASH ||
                         f.stats.end_reason == uav_dqn::EpisodeStats::END_COLLISION;
    if (crashed && !f.x.empty()) {
      const double x = f.x.back(), y = f.y.back();
      plot.add({"", {x - d, x + d, x, x - d, x + d}, {y - d, y + d, y, y + d, y - d}, c, 2});
    }
  }
  return plot.render();
}

}  // namespace

int main(int argc, char** argv) {
  std::string in, out, label, world, worlds_dir = std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds";
  bool bad = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--label" && i + 1 < argc) label = argv[++i];
    else if (a == "--world" && i + 1 < argc) world = argv[++i];
    else if (a == "--worlds" && i + 1 < argc) worlds_dir = argv[++i];
    else if (!a.empty() && a[0] != '-' && in.empty()) in = a;
    else bad = true;
  }
  if (in.empty() || bad) {
    std::fprintf(stderr, "usage: flight_steps FLIGHTS [--out DIR] [--label NAME] [--world WORLD [--worlds DIR]]\n"
                         "  FLIGHTS: an evaluation's directory (its flights_0.bag) or a bag\n"
                         "  writes DIR/steps.csv and DIR/trajectories.png (DIR: the bag's directory)\n"
                         "  WORLD: the flights' world (as evaluate.launch's world:=), drawn under them\n");
    return 2;
  }
  try {
    fs::path bag = in;
    if (fs::is_directory(bag)) bag /= "flights_0.bag";
    if (!fs::exists(bag)) throw std::runtime_error(bag.string() + ": no such bag (was the evaluation recorded?)");
    const fs::path dir = out.empty() ? fs::absolute(bag).parent_path() : fs::path(out);
    if (label.empty()) label = fs::absolute(bag).parent_path().filename().string();
    std::vector<Flight> flights;
    const std::string csv = stepsCsv(read(bag.string()), bag.string(), flights);
    const double z = medianHeight(flights);
    Backdrop map;
    if (!world.empty()) {
      try {
        map = worldSlice(uav_dqn::sim::loadWorld(world, worlds_dir), z);
      } catch (const std::exception& e) {
        throw std::runtime_error("--world " + world + ": " + e.what());
      }
    }
    const std::string png = pngBytes(trajectories(flights, label, world.empty() ? nullptr : &map, z));
    fs::create_directories(dir);
    uav_dqn::writeFileAtomically((dir / "steps.csv").string(), csv);
    uav_dqn::writeFileAtomically((dir / "trajectories.png").string(), png);
    std::printf("flight_steps: %zu flights of %s: wrote %s/steps.csv and trajectories.png\n", flights.size(),
                label.c_str(), dir.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flight_steps: %s\n", e.what());
    return 1;
  }
  return 0;
}
