// flight_report: the report of validation flights (the paper's Tables 4-5), live. Listens to one
// agent's episode_stats, prints each flight as it ends (safe flight distance, processing time per
// metre, how it ended) and, after ~flights of them, the mean, spread, min and max, writes
// flights.csv and flights.md into the evaluation's directory and exits (evaluate.launch ends with it).
//
// The directory is ~run_dir, or a new RUNS_ROOT/flights_TIMESTAMP_LABEL; it is published as
// ~active_run_dir ("RUN_TOKEN|DIR") for run_recorder.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include <ros/ros.h>

#include "common/atomic_file.h"
#include "common/params.h"
#include "common/run_dir.h"
#include "evaluation/episode_record.h"
#include "uav_dqn/EpisodeStats.h"
#include "uav_dqn/EpisodeWorld.h"

namespace fs = std::filesystem;
using uav_dqn::evaluation::EpisodeRecord;
using uav_dqn::evaluation::endReasonName;

namespace {

std::string spreadText(const uav_dqn::evaluation::Spread& s, const char* unit, int digits) {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%.*f %s +- %.*f (min %.*f, max %.*f)", digits, s.mean, unit, digits, s.stddev, digits,
                s.min, digits, s.max);
  return buf;
}

class FlightReport {
 public:
  FlightReport(ros::NodeHandle nh, ros::NodeHandle pnh) {
    const uav_dqn::Params p(pnh);
    flights_ = p.integer("flights", 5, 1, 1'000'000);
    label_ = p.text("label", "policy");
    dir_ = p.text("run_dir", "");
    if (dir_.empty())
      dir_ = uav_dqn::freshDirectory(p.text("runs_root", std::string(std::getenv("HOME") ? std::getenv("HOME") : ".") +
                                                            "/uav_dqn_runs"),
                                     "flights_" + uav_dqn::timestamp() + "_" + label_);
    fs::create_directories(dir_);
    pnh.setParam("active_run_dir", p.text("run_token", "") + "|" + dir_);
    // Which world each flight flew in and how far its start lets it get (a set of worlds). The
    // flights are listened to only once this link to the sim stands (and half a second more): the
    // actor starts flying when every episode_stats listener is there, and a latched topic gives a
    // late subscriber only its last message, so an earlier start would lose the first flights' worlds.
    world_sub_ = nh.subscribe<uav_dqn::EpisodeWorld>("episode_world", 100, [this](const uav_dqn::EpisodeWorld::ConstPtr& w) {
      worlds_[w->episode] = {w->world, w->reach_m};
    });
    nh_ = nh;
    started_ = ros::WallTime::now();
    // Every flight is written with its world: after the last flight the report waits up to
    // world_wait_s for the worlds still on their way (a loaded machine), then fails naming them.
    world_wait_s_ = p.number("world_wait_s", 30.0, 0.0, 3600.0);
    timer_ = nh.createWallTimer(ros::WallDuration(0.1), [this](const ros::WallTimerEvent&) {
      if (!sub_) {
        const ros::WallTime now = ros::WallTime::now();
        if (world_sub_.getNumPublishers() > 0 && linked_.isZero()) linked_ = now;
        const bool linked = !linked_.isZero() && (now - linked_).toSec() >= 0.5;
        if (linked || (now - started_).toSec() >= world_wait_s_) {
          if (!linked) ROS_WARN("flight_report: no episode_world publisher after %.0f s: listening to the flights anyway", world_wait_s_);
          sub_ = nh_.subscribe("episode_stats", 100, &FlightReport::onEpisode, this);
        }
      }
      tryFinish();
    });
    ROS_INFO("flight_report: %d validation flights of %s into %s", flights_, label_.c_str(), dir_.c_str());
  }

 private:
  void onEpisode(const uav_dqn::EpisodeStats::ConstPtr& s) {
    if (done_) return;
    const EpisodeRecord r = uav_dqn::evaluation::toRecord(*s);
    flights_seen_.push_back(r);
    ROS_INFO("flight %zu/%d: %.2f m in %u steps, %.4f s per metre, ended by %s", flights_seen_.size(), flights_,
             r.distance_m, r.steps, r.time_per_metre_s, endReasonName(r.end_reason));
    if (static_cast<int>(flights_seen_.size()) == flights_) {
      last_flight_ = ros::WallTime::now();
      tryFinish();
    }
  }

  // The flights whose world has not arrived, as "episode 3, episode 7".
  std::string missingWorlds() const {
    std::string missing;
    for (const EpisodeRecord& e : flights_seen_)
      if (!worlds_.count(e.episode)) missing += (missing.empty() ? "episode " : ", episode ") + std::to_string(e.episode);
    return missing;
  }

  void tryFinish() {
    if (done_ || static_cast<int>(flights_seen_.size()) < flights_) return;
    const std::string missing = missingWorlds();
    if (missing.empty()) return finish();
    if ((ros::WallTime::now() - last_flight_).toSec() < world_wait_s_) return;
    done_ = failed_ = true;
    ROS_FATAL("flight_report: no episode_world message for %s within %.0f s of the last flight (is the sim publishing "
              "episode_world?): a flight without its world would be a figure attributed to nothing, so no flights.csv "
              "is written",
              missing.c_str(), world_wait_s_);
    ros::shutdown();
  }

 public:
  bool failed() const { return failed_; }

 private:

  void finish() {
    done_ = true;
    const auto f = uav_dqn::evaluation::summarizeFlights(flights_seen_);
    std::ostringstream csv, md;
    csv << "flight,agent,episode,steps,safe_flight_distance_m,time_per_metre_s,cumulative_reward,end_reason,world,reach_m\n";
    md << "# Validation flights: " << label_ << "\n\n| flight | distance (m) | time per metre (s) | steps | ended by |\n"
       << "|---|---|---|---|---|\n";
    for (size_t i = 0; i < flights_seen_.size(); ++i) {
      const EpisodeRecord& e = flights_seen_[i];
      csv << i << ',' << e.agent << ',' << e.episode << ',' << e.steps << ',' << e.distance_m << ','
          << e.time_per_metre_s << ',' << e.cumulative_reward << ',' << endReasonName(e.end_reason) << ',';
      const auto& w = worlds_.at(e.episode);  // the sim's episode counter; tryFinish waited for every one
      csv << w.first << ',' << w.second << '\n';
      char row[200];
      std::snprintf(row, sizeof row, "| %zu | %.2f | %.4f | %u | %s |\n", i, e.distance_m, e.time_per_metre_s, e.steps,
                    endReasonName(e.end_reason));
      md << row;
    }
    const std::string distance = spreadText(f.distance_m, "m", 2), time = spreadText(f.time_per_metre_s, "s", 4);
    md << "\nFlight distance: " << distance << "  \nProcessing time per metre: " << time << "  \nEnded by: "
       << f.crashes << " crash, " << f.collisions << " collision, " << f.timeouts << " timeout, " << f.capped
       << " distance cap\nSuccess rate: " << f.capped << "/" << f.flights
       << " (reached the distance cap, or the end of the world from that start, without crashing)\n";
    uav_dqn::writeFileAtomically(dir_ + "/flights.csv", csv.str());
    uav_dqn::writeFileAtomically(dir_ + "/flights.md", md.str());
    ROS_INFO("flight_report: %s over %zu flights\n  flight distance: %s\n  processing time per metre: %s\n"
             "  ended by: %zu crash, %zu collision, %zu timeout, %zu distance cap\n  success rate: %zu/%zu\n"
             "  wrote %s/flights.{csv,md}",
             label_.c_str(), f.flights, distance.c_str(), time.c_str(), f.crashes, f.collisions, f.timeouts, f.capped,
             f.capped, f.flights, dir_.c_str());
    // The recorder got the last EpisodeStats with this node; give it a moment to write it.
    ros::WallDuration(1.0).sleep();
    ros::shutdown();
  }

  int flights_ = 5;
  bool done_ = false, failed_ = false;
  double world_wait_s_ = 30.0;
  ros::WallTime last_flight_, linked_, started_;
  ros::WallTimer timer_;
  ros::NodeHandle nh_;
  std::string label_, dir_;
  std::vector<EpisodeRecord> flights_seen_;
  std::map<uint32_t, std::pair<std::string, double>> worlds_;  // episode: world argument, reach_m
  ros::Subscriber sub_, world_sub_;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "flight_report");
  ros::NodeHandle nh, pnh("~");  // outlive the try block (see actor_node.cpp)
  try {
    FlightReport report(nh, pnh);
    ros::spin();
    if (report.failed()) return 1;
  } catch (const std::exception& e) {
    ROS_FATAL("flight_report: %s", e.what());
    return 1;
  }
  return 0;
}
