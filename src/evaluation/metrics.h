// The paper's training metrics (Eqs. 14-17), free of ROS: per-episode cumulative reward R_i and
// safe flight distance D_i; over the stable phase (from the episode where learning starts to the
// last) the top and bottom 5 % dropped and the rest averaged (R_ave, D_ave); R_max and D_max over
// all episodes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace uav_dqn::evaluation {

struct EpisodeRecord {
  std::string agent;
  uint32_t episode = 0;
  uint64_t iteration = 0;  // the agent's actions at the episode's end
  double end_time_s = 0;   // stamp of the episode's last observation (sim time)
  uint32_t steps = 0;
  double cumulative_reward = 0;
  double distance_m = 0;
  int end_reason = 0;
  double time_per_metre_s = 0;
  uint64_t memory_bytes = 0;
  double greedy_probability = 0;  // the exploration schedule's greedy probability at the episode's end
};

struct RunMetrics {
  size_t episodes = 0, stable_from = 0;  // index of the first episode of the stable phase
  double r_ave = 0, d_ave = 0, r_max = 0, d_max = 0;
  double greedy_probability = 0;  // mean over the stable phase: the metrics were earned acting this greedily
  uint64_t peak_memory_bytes = 0;
};

// Mean after dropping floor(fraction * n) values at each end of the sorted values.
double trimmedMean(std::vector<double> values, double fraction);

// Throws std::invalid_argument when there are no episodes or stable_from is past the last one.
RunMetrics computeMetrics(const std::vector<EpisodeRecord>& episodes, size_t stable_from, double trim = 0.05);

// The documented automatic rule: learning starts at the first update, so the stable phase starts at
// the first episode that ends at or after it (first_update_time_s < 0: no update, from episode 0).
size_t stablePhaseStart(const std::vector<EpisodeRecord>& episodes, double first_update_time_s);

// The validation flights of one policy (the paper's Tables 4-5): safe flight distance and processing
// time per metre, each as mean, sample standard deviation, min and max over the flights (time per
// metre over the flights that flew some distance).
struct Spread {
  size_t n = 0;
  double mean = 0, stddev = 0, min = 0, max = 0;  // NaN when n is 0 (stddev: when n < 2)
};
Spread spreadOf(const std::vector<double>& values);  // non-finite values are left out

struct FlightSummary {
  size_t flights = 0;
  Spread distance_m, time_per_metre_s;
  size_t crashes = 0, collisions = 0, timeouts = 0, capped = 0;  // by EpisodeStats end reason
};
FlightSummary summarizeFlights(const std::vector<EpisodeRecord>& flights);

// Improvement of b over a in percent: (b - a) / |a| * 100 (NaN when a is 0).
double improvementPercent(double a, double b);

// A run directory's bags in order: train_N.bag, or its split chunks train_N_0.bag, train_N_1.bag,
// ... (N counts the launches of a resumed run). Throws std::runtime_error for a chunk a stopped
// recorder left .active, or for a directory without any.
std::vector<std::string> runBags(const std::string& dir);

}  // namespace uav_dqn::evaluation
