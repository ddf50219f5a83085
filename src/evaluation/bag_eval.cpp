// bag_eval: the paper's training metrics (Eqs. 14-17) from recorded runs.
//   rosrun uav_dqn bag_eval RUN [OTHER] [--out DIR] [--stable-from N] [--labels A[,B]]
// RUN and OTHER: a bag, or a run directory whose train_0.bag, train_1.bag, ... (a resumed run) are
// read as one run.
// Per run: episodes, the stable phase, R_ave, D_ave (top and bottom 5 % dropped), R_max, D_max, peak
// memory; with two runs a table in the shape of the paper's Tables 2-3 with the improvement in
// percent; with --out DIR, a CSV of the per-episode series and of the metrics of each run, and PNG
// plots as the paper's figures (runs overlaid): cumulative reward and safe flight distance per
// episode (raw, light, and a trailing moving average over 5 % of the episodes, at least 1), and
// resident memory over iterations (the learner's from TrainStats, the first agent's actor from
// EpisodeStats). The stable phase starts at
// episode index N (--stable-from) or, by default, at the first episode that ends after the
// learner's first update (the first /learner/train_stats with updates > 0). A training's
// demonstration episodes (flown by the rule: their actions SOURCE_SCRIPTED on /uavN/action) are
// left out of the metrics, the CSVs and the curves, which are the policy's own; the count is said.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <algorithm>
#include <tuple>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "evaluation/bag_read.h"
#include "evaluation/episode_record.h"
#include "evaluation/metrics.h"
#include "evaluation/plot.h"
#include "uav_dqn/Action.h"
#include "uav_dqn/EpisodeStats.h"
#include "uav_dqn/TrainStats.h"

using namespace uav_dqn::evaluation;
namespace fs = std::filesystem;

namespace {

struct Run {
  std::string path, label;  // label: the run directory and the bag, e.g. 20261212-093126_train_0
  std::vector<EpisodeRecord> episodes;
  size_t demonstrations = 0;  // episodes flown by the rule, left out of `episodes`
  double first_update_time_s = -1;
  std::vector<double> learner_steps, learner_memory_mib;  // TrainStats: env_steps, resident memory
  RunMetrics metrics;
};

// One bag's episodes and learner statistics, appended to `run`.
void readBagInto(const std::string& path, Run& run) {
  std::set<std::pair<std::string, uint32_t>> demonstrated;  // (agent, episode) with an action of the rule's
  forEachMessage(path, {"uav_dqn/EpisodeStats"}, "*/episode_stats", [&](const rosbag::MessageInstance& m) {
    if (auto s = m.instantiate<uav_dqn::EpisodeStats>()) {
      if (demonstrated.erase({s->agent, s->episode})) ++run.demonstrations;
      else run.episodes.push_back(toRecord(*s));
    } else if (auto a = m.instantiate<uav_dqn::Action>()) {
      if (a->source == uav_dqn::Action::SOURCE_SCRIPTED) demonstrated.insert({agentOf(m.getTopic()), a->episode});
    } else if (auto t = m.instantiate<uav_dqn::TrainStats>()) {
      if (t->updates > 0 && run.first_update_time_s < 0) run.first_update_time_s = m.getTime().toSec();
      run.learner_steps.push_back(static_cast<double>(t->env_steps));
      run.learner_memory_mib.push_back(t->memory_rss_bytes / 1048576.0);
    }
  });
}

// A bag, or a run directory: its train_0.bag, train_1.bag, ... (a resumed run) read as one run.
Run readRun(const std::string& path) {
  if (!fs::exists(path)) throw std::runtime_error(path + ": no such bag or run directory");
  Run run;
  run.path = path;
  const fs::path p = fs::absolute(path);
  if (fs::is_directory(p)) {
    run.label = p.filename().string();
    for (const std::string& bag : uav_dqn::evaluation::runBags(p.string())) readBagInto(bag, run);
  } else {
    run.label = p.parent_path().filename().string() + "_" + p.stem().string();
    readBagInto(path, run);
  }
  if (run.episodes.empty() && run.demonstrations > 0)
    throw std::runtime_error(path + ": every finished episode was flown by a rule (SOURCE_SCRIPTED actions): a reference "
                             "policy's flights are flight_report's");
  if (run.episodes.empty()) throw std::runtime_error(path + ": the bag holds no finished episode");
  if (run.demonstrations > 0)
    std::printf("%s: %zu demonstration episodes (flown by the rule) left out; the figures are the policy's own %zu\n",
                path.c_str(), run.demonstrations, run.episodes.size());
  return run;
}

void write(const fs::path& file, const std::string& text) {
  uav_dqn::writeFileAtomically(file.string(), text);
  std::printf("wrote %s\n", file.c_str());
}

// The per-episode series and the metrics of one run, as CSV.
void writeCsvs(const Run& run, const fs::path& out) {
  std::ostringstream f;
  f << "index,agent,episode,iteration,end_time_s,steps,cumulative_reward,safe_flight_distance_m,end_reason,"
       "time_per_metre_s,memory_bytes,greedy_probability\n";
  for (size_t i = 0; i < run.episodes.size(); ++i) {
    const EpisodeRecord& e = run.episodes[i];
    f << i << ',' << e.agent << ',' << e.episode << ',' << e.iteration << ',' << e.end_time_s << ',' << e.steps << ','
      << e.cumulative_reward << ',' << e.distance_m << ',' << e.end_reason << ',' << e.time_per_metre_s << ','
      << e.memory_bytes << ',' << e.greedy_probability << '\n';
  }
  write(out / (run.label + "_episodes.csv"), f.str());
  const RunMetrics& m = run.metrics;
  std::ostringstream g;
  g << "bag,episodes,stable_from,r_ave,d_ave_m,r_max,d_max_m,peak_memory_bytes,greedy_probability\n"
    << run.path << ',' << m.episodes << ',' << m.stable_from << ',' << m.r_ave << ',' << m.d_ave << ',' << m.r_max
    << ',' << m.d_max << ',' << m.peak_memory_bytes << ',' << m.greedy_probability << '\n';
  write(out / (run.label + "_metrics.csv"), g.str());
}

// The per-episode curves (raw and smoothed) and memory over iterations, all runs overlaid.
void writePlots(const std::vector<Run>& runs, const fs::path& out) {
  std::string prefix = runs[0].label;
  for (size_t i = 1; i < runs.size(); ++i) prefix += "_vs_" + runs[i].label;
  LinePlot reward("Cumulative reward per episode", "episode", "cumulative reward");
  LinePlot distance("Safe flight distance per episode", "episode", "safe flight distance (m)");
  LinePlot memory("Memory usage", "iterations", "resident memory (MiB)");
  bool any_memory = false;
  for (size_t i = 0; i < runs.size(); ++i) {
    const Run& r = runs[i];
    const cv::Scalar c = paletteColour(i);
    std::vector<double> idx, ret, dist, actor_it, actor_mem;
    for (size_t k = 0; k < r.episodes.size(); ++k) {
      const EpisodeRecord& e = r.episodes[k];
      idx.push_back(static_cast<double>(k)), ret.push_back(e.cumulative_reward), dist.push_back(e.distance_m);
      if (e.agent == r.episodes[0].agent && e.memory_bytes > 0)
        actor_it.push_back(static_cast<double>(e.iteration)), actor_mem.push_back(e.memory_bytes / 1048576.0);
    }
    const size_t window = std::max<size_t>(1, r.episodes.size() / 20);
    // Every run's raw curve under every run's smoothed one, so that no smoothed curve is hidden.
    reward.add({"", idx, ret, lightColour(c), 1}, LinePlot::kBack);
    distance.add({"", idx, dist, lightColour(c), 1}, LinePlot::kBack);
    reward.add({r.label, idx, movingAverage(ret, window), c, 2});
    distance.add({r.label, idx, movingAverage(dist, window), c, 2});
    if (!r.learner_steps.empty()) memory.add({r.label + " learner", r.learner_steps, r.learner_memory_mib, c, 2});
    if (!actor_it.empty()) memory.add({r.label + " actor " + r.episodes[0].agent, actor_it, actor_mem, lightColour(c), 2});
    any_memory |= !r.learner_steps.empty() || !actor_it.empty();
  }
  std::vector<std::pair<std::string, LinePlot*>> plots{{"reward", &reward}, {"distance", &distance}};
  if (any_memory) plots.emplace_back("memory", &memory);
  for (auto& [name, plot] : plots) {
    write(out / (prefix + "_" + name + ".png"), pngBytes(plot->render()));
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> bags;
  std::string out;
  long stable_from = -1;
  std::vector<std::string> labels;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--labels" && i + 1 < argc) {
      std::stringstream ss(argv[++i]);
      for (std::string l; std::getline(ss, l, ',');) labels.push_back(l);
    }
    else if (a == "--stable-from" && i + 1 < argc) {
      char* end = nullptr;
      stable_from = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || stable_from < 0) {
        std::fprintf(stderr, "bag_eval: --stable-from '%s' is not an episode index (0, 1, ...)\n", argv[i]);
        return 2;
      }
    }
    else if (!a.empty() && a[0] != '-') bags.push_back(a);
    else bags.clear(), i = argc;
  }
  if (bags.empty() || bags.size() > 2 || (!labels.empty() && labels.size() != bags.size())) {
    std::fprintf(stderr, "usage: bag_eval RUN [OTHER] [--out DIR] [--stable-from N] [--labels A[,B]]\n"
                         "  RUN, OTHER: a bag, or a run directory (its train_N.bag read as one run)\n"
                         "  labels (one per run) name the runs in the table, plots and files; default RUNDIR_BAG\n");
    return 2;
  }
  try {
    std::vector<Run> runs;
    for (const auto& b : bags) {
      Run r = readRun(b);
      if (!labels.empty()) r.label = labels[runs.size()];
      const size_t start = stable_from >= 0 ? static_cast<size_t>(stable_from) : stablePhaseStart(r.episodes, r.first_update_time_s);
      r.metrics = computeMetrics(r.episodes, start);
      std::printf("%s: %zu episodes, stable phase from episode index %zu%s\n", b.c_str(), r.metrics.episodes,
                  r.metrics.stable_from, stable_from >= 0 ? " (given)" : " (first episode after the first update)");
      std::printf("  R_ave %.4f  D_ave %.3f m  R_max %.4f  D_max %.3f m  peak memory %.1f MiB\n", r.metrics.r_ave,
                  r.metrics.d_ave, r.metrics.r_max, r.metrics.d_max, r.metrics.peak_memory_bytes / 1048576.0);
      runs.push_back(std::move(r));
    }
    if (runs.size() == 2) {
      const RunMetrics &a = runs[0].metrics, &b = runs[1].metrics;
      std::printf("\n| metric | %s | %s | improvement |\n|---|---|---|---|\n", runs[0].label.c_str(),
                  runs[1].label.c_str());
      const std::pair<const char*, std::pair<double, double>> rows[] = {
          {"R_ave", {a.r_ave, b.r_ave}}, {"D_ave (m)", {a.d_ave, b.d_ave}},
          {"R_max", {a.r_max, b.r_max}}, {"D_max (m)", {a.d_max, b.d_max}}};
      for (const auto& [name, v] : rows)
        std::printf("| %s | %.4f | %.4f | %+.1f %% |\n", name, v.first, v.second, improvementPercent(v.first, v.second));
    }
    if (!out.empty()) {
      fs::create_directories(out);
      for (const Run& r : runs) writeCsvs(r, out);
      writePlots(runs, out);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bag_eval: %s\n", e.what());
    return 1;
  }
  return 0;
}
