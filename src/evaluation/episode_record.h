// An EpisodeStats message as the evaluation core's EpisodeRecord (bag_eval, flight_report).
#pragma once

#include "evaluation/metrics.h"
#include "uav_dqn/EpisodeStats.h"

namespace uav_dqn::evaluation {

// EpisodeStats.end_reason as the reports write it (flights.csv, steps.csv).
inline const char* endReasonName(int reason) {
  static const char* names[] = {"crash", "collision", "timeout", "distance cap", "aborted"};
  return reason >= 0 && reason < 5 ? names[reason] : "unknown";
}

inline EpisodeRecord toRecord(const uav_dqn::EpisodeStats& s) {
  EpisodeRecord r;
  r.agent = s.agent, r.episode = s.episode, r.iteration = s.iteration, r.end_time_s = s.header.stamp.toSec();
  r.steps = s.steps, r.cumulative_reward = s.cumulative_reward, r.distance_m = s.safe_flight_distance_m;
  r.end_reason = s.end_reason, r.time_per_metre_s = s.time_per_metre_s, r.memory_bytes = s.memory_rss_bytes;
  r.greedy_probability = s.greedy_probability;
  return r;
}

}  // namespace uav_dqn::evaluation
