#include "learner/progress.h"

#include <cstdio>

namespace uav_dqn::learner {

std::string hms(double s) {
  if (!(s >= 0) || s > 1e7) return "--:--:--";
  const long t = static_cast<long>(s);
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%02ld:%02ld:%02ld", t / 3600, (t / 60) % 60, t % 60);
  return buf;
}

namespace {
std::string fixed(double v, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, v);
  return buf;
}
}  // namespace

std::string progressLine(const Progress& p) {
  const bool episodes = p.recent > 0, updates = p.updates_in_window > 0;
  std::string line = "it " + std::to_string(p.iterations) + "/" + std::to_string(p.max_iterations) + " | episodes " +
                     std::to_string(p.episodes) + " | return last " + (episodes ? fixed(p.last_return, 2) : "-") +
                     " mean" + std::to_string(p.recent) + " " + (episodes ? fixed(p.mean_return, 2) : "-") +
                     " | distance mean " + (episodes ? fixed(p.mean_distance_m, 1) + " m" : "-") + " | greedy p " +
                     fixed(p.greedy_probability, 2) + " | loss " + (updates ? fixed(p.loss_sum / p.updates_in_window, 4) : "-") +
                     " | " + fixed(p.steps_per_s, 1) + " steps/s | " + fixed(p.updates_per_s, 2) + " updates/s";
  if (p.target_frames > 0)
    line += " | target features reused " +
            fixed(100.0 * (p.target_frames - p.target_frames_computed) / static_cast<double>(p.target_frames), 0) + " %";
  else
    line += " | target features reused -";
  // The ETA is the remaining iterations at the training's rate: before the first update (the random
  // phase, several times faster) there is no such rate yet.
  const bool eta_known = updates && p.max_iterations > 0 && p.steps_per_s > 0;
  line += " | ETA " + (eta_known ? hms((p.max_iterations - p.iterations) / p.steps_per_s) : std::string("-"));
  return line;
}

}  // namespace uav_dqn::learner
