#include "evaluation/metrics.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <regex>
#include <stdexcept>
#include <tuple>

namespace uav_dqn::evaluation {

double trimmedMean(std::vector<double> v, double fraction) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const size_t k = static_cast<size_t>(std::floor(fraction * static_cast<double>(v.size())));
  double sum = 0;
  for (size_t i = k; i < v.size() - k; ++i) sum += v[i];
  return sum / static_cast<double>(v.size() - 2 * k);
}

RunMetrics computeMetrics(const std::vector<EpisodeRecord>& e, size_t stable_from, double trim) {
  if (e.empty()) throw std::invalid_argument("no episodes");
  if (stable_from >= e.size())
    throw std::invalid_argument("the stable phase starts at episode index " + std::to_string(stable_from) +
                                ", past the last of " + std::to_string(e.size()));
  RunMetrics m;
  m.episodes = e.size();
  m.stable_from = stable_from;
  std::vector<double> r, d;
  double greedy = 0;
  m.r_max = -std::numeric_limits<double>::infinity();
  m.d_max = 0;
  for (size_t i = 0; i < e.size(); ++i) {
    m.r_max = std::max(m.r_max, e[i].cumulative_reward);
    m.d_max = std::max(m.d_max, e[i].distance_m);
    m.peak_memory_bytes = std::max(m.peak_memory_bytes, e[i].memory_bytes);
    if (i >= stable_from) r.push_back(e[i].cumulative_reward), d.push_back(e[i].distance_m), greedy += e[i].greedy_probability;
  }
  m.greedy_probability = greedy / static_cast<double>(r.size());
  m.r_ave = trimmedMean(r, trim);
  m.d_ave = trimmedMean(d, trim);
  return m;
}

size_t stablePhaseStart(const std::vector<EpisodeRecord>& e, double first_update_time_s) {
  if (first_update_time_s < 0) return 0;
  for (size_t i = 0; i < e.size(); ++i)
    if (e[i].end_time_s >= first_update_time_s) return i;
  return e.empty() ? 0 : e.size() - 1;
}

Spread spreadOf(const std::vector<double>& values) {
  Spread s;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.mean = s.stddev = s.min = s.max = nan;
  double sum = 0;
  for (double v : values) {
    if (!std::isfinite(v)) continue;
    s.min = s.n ? std::min(s.min, v) : v;
    s.max = s.n ? std::max(s.max, v) : v;
    sum += v, ++s.n;
  }
  if (s.n == 0) return s;
  s.mean = sum / static_cast<double>(s.n);
  if (s.n > 1) {
    double sq = 0;
    for (double v : values)
      if (std::isfinite(v)) sq += (v - s.mean) * (v - s.mean);
    s.stddev = std::sqrt(sq / static_cast<double>(s.n - 1));
  }
  return s;
}

FlightSummary summarizeFlights(const std::vector<EpisodeRecord>& flights) {
  FlightSummary f;
  f.flights = flights.size();
  std::vector<double> d, t;
  for (const EpisodeRecord& e : flights) {
    d.push_back(e.distance_m);
    t.push_back(e.distance_m > 0 ? e.time_per_metre_s : std::numeric_limits<double>::quiet_NaN());
    // EpisodeStats.END_*: 0 crash, 1 collision, 2 timeout, 3 distance cap.
    f.crashes += e.end_reason == 0, f.collisions += e.end_reason == 1;
    f.timeouts += e.end_reason == 2, f.capped += e.end_reason == 3;
  }
  f.distance_m = spreadOf(d);
  f.time_per_metre_s = spreadOf(t);
  return f;
}

double improvementPercent(double a, double b) {
  return a == 0 ? std::numeric_limits<double>::quiet_NaN() : (b - a) / std::abs(a) * 100.0;
}

std::vector<std::string> runBags(const std::string& dir) {
  namespace fs = std::filesystem;
  const std::regex name(R"(train_(\d+)(?:_(\d+))?\.bag(\.active)?)");
  std::vector<std::tuple<long, long, std::string>> bags;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::smatch m;
    const std::string f = e.path().filename().string();
    if (!std::regex_match(f, m, name)) continue;
    if (m[3].matched)
      throw std::runtime_error(dir + ": " + f + " was left by a stopped recorder: rosbag reindex it and drop "
                               ".active (scripts/experiment.py reproduce does) before reading the run");
    bags.emplace_back(std::stol(m[1]), m[2].matched ? std::stol(m[2]) : -1, e.path().string());
  }
  if (bags.empty()) throw std::runtime_error(dir + ": the run directory holds no train_0.bag");
  std::sort(bags.begin(), bags.end());
  std::vector<std::string> paths;
  for (const auto& b : bags) paths.push_back(std::get<2>(b));
  return paths;
}

}  // namespace uav_dqn::evaluation
