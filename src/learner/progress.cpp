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
// v with `decimals` decimals and its unit, or "-" when it has no value yet.
std::string figure(bool known, double v, int decimals, const char* unit = "") {
  if (!known) return "-";
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f%s", decimals, v, unit);
  return buf;
}
}  // namespace

std::string progressLine(const Progress& p) {
  const bool episodes = p.recent > 0, updates = p.updates_in_window > 0;
  const double reused = p.target_frames > 0 ? 100.0 * (p.target_frames - p.target_frames_computed) /
                                                  static_cast<double>(p.target_frames)
                                            : 0;
  // The ETA is the remaining iterations at the training's rate: before the first update (the random
  // phase, several times faster) there is no such rate yet.
  const bool eta_known = updates && p.max_iterations > 0 && p.steps_per_s > 0;
  const double n = updates ? p.updates_in_window : 1;
  const std::string demonstrations =
      p.demonstrations ? " | demonstrations " + figure(updates, 100.0 * p.demonstration_share_sum / n, 0, " %") +
                             " of the batch, margin loss " + figure(updates, p.margin_loss_sum / n, 4)
                       : "";
  return "it " + std::to_string(p.iterations) + "/" + std::to_string(p.max_iterations) + " | episodes " +
         std::to_string(p.episodes) + " | return last " + figure(episodes, p.last_return, 2) + " mean" +
         std::to_string(p.recent) + " " + figure(episodes, p.mean_return, 2) + " | distance mean " +
         figure(episodes, p.mean_distance_m, 1, " m") + " | greedy p " + figure(true, p.greedy_probability, 2) +
         " | loss " + figure(updates, updates ? p.loss_sum / p.updates_in_window : 0, 4) + " | " +
         figure(true, p.steps_per_s, 1) + " steps/s | " + figure(true, p.updates_per_s, 2) +
         " updates/s | target features reused " + figure(p.target_frames > 0, reused, 0, " %") + demonstrations + " | ETA " +
         (eta_known ? hms((p.max_iterations - p.iterations) / p.steps_per_s) : std::string("-"));
}

}  // namespace uav_dqn::learner
