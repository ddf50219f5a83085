#include "sim/reach_planner.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>
#include <tuple>

namespace uav_dqn::sim {

void PlannerConfig::validate() const {
  auto fail = [](const std::string& what) { throw std::invalid_argument("planner: " + what); };
  if (beam_width < 1 || beam_width > 4096) fail("beam_width must be in [1, 4096]");
  if (!(cell_m > 0.0 && cell_m <= 10.0)) fail("cell_m must be in (0, 10] m");
  if (!(yaw_sector_deg > 0.0 && yaw_sector_deg <= 360.0)) fail("yaw_sector_deg must be in (0, 360]");
  if (plan_width < 8 || plan_width > CameraModel::kMaxPixels) fail("plan_width must be in [8, 8192] px");
  if (!(crash_margin >= 0.0 && crash_margin <= 10.0)) fail("crash_margin must be in [0, 10]");
  if (!(distance_cap_m > 0.0 && std::isfinite(distance_cap_m))) fail("distance_cap_m must be a positive distance");
  if (max_steps < 1) fail("max_steps must be at least 1");
}

namespace {

SimConfig planningConfig(const SimConfig& flight, const PlannerConfig& p) {
  SimConfig c = flight;
  c.camera.supersample = 1;
  c.camera.height = std::max(8, static_cast<int>(std::lround(static_cast<double>(p.plan_width) * flight.camera.height /
                                                                flight.camera.width)));
  c.camera.width = p.plan_width;
  c.start_min_view_m = 0.0;  // the flight camera's simulator checks the starts
  c.depth_sensor.enabled = false;
  c.depth_sensor_ranges.enabled = false;
  c.randomization.enabled = false;
  return c;
}

}  // namespace

ReachPlanner::ReachPlanner(const World& world, const SimConfig& flight, PlannerConfig config)
    : config_((config.validate(), config)),
      plan_(world, planningConfig(flight, config)),
      flight_(world, flight),
      reward_(flight.reward) {
  plan_depth_.resize(static_cast<size_t>(plan_.config().camera.width) * plan_.config().camera.height);
  flight_depth_.resize(static_cast<size_t>(flight.camera.width) * flight.camera.height);
}

PlannedFlight ReachPlanner::replay(const StartPose& start, const std::vector<int>& actions) {
  PlannedFlight out;
  out.planned_steps = static_cast<int>(actions.size());
  const CameraModel& cam = flight_.config().camera;
  flight_.resetTo(start);  // throws for a start that is not free
  out.path.push_back(start.position);
  for (const int a : actions) {
    const DroneState& s = flight_.step(a);
    out.actions.push_back(a);
    out.distance_m = s.distance_m;
    out.spread_m = std::max(out.spread_m, (s.position - start.position).norm());
    out.path.push_back(s.position);
    if (s.collision || s.out_of_bounds) return out.end = "collision", out;
    flight_.render(flight_depth_.data(), nullptr);
    if (reward_.compute(flight_depth_.data(), cam.width, cam.height, cam.width).crash) return out.end = "crash", out;
    if (s.distance_m >= config_.distance_cap_m) return out.end = "distance cap", out;
    if (static_cast<int>(s.step) >= config_.max_steps) return out.end = "timeout", out;
  }
  out.end = "no action";
  return out;
}

PlannedFlight ReachPlanner::fly(const StartPose& start) {
  struct Node {
    StartPose pose;
    int parent = -1;  // in the previous level
    int action = -1;
    double open = 0.0;  // the mean clipped depth of its planning image, metres
  };
  const CameraModel& cam = plan_.config().camera;
  const double floor = flight_.config().reward.crash_threshold * (1.0 + config_.crash_margin);
  const double step_m = plan_.config().actions.step_m;
  const double thresh = flight_.config().reward.thresh_m;
  // A step more than the cap's share of steps: the flight sums its steps' lengths, which may stay a
  // rounding error under the cap after exactly cap / step_m of them.
  const int needed = std::min(config_.max_steps, static_cast<int>(std::ceil(config_.distance_cap_m / step_m)) + 1);
  std::vector<std::vector<Node>> levels{{Node{start}}};
  plan_.resetTo(start);  // throws for a start that is not free
  while (static_cast<int>(levels.size()) <= needed) {
    // Per cell and yaw sector, the child with the most open view.
    std::map<std::tuple<long, long, long, long>, Node> best;
    const std::vector<Node>& beam = levels.back();
    for (int i = 0; i < static_cast<int>(beam.size()); ++i) {
      for (int a = 0; a < plan_.config().actions.size(); ++a) {
        plan_.resetTo(beam[i].pose);
        const DroneState& s = plan_.step(a);
        if (s.collision || s.out_of_bounds) continue;
        plan_.render(plan_depth_.data(), nullptr);
        const reward::RewardResult r = reward_.compute(plan_depth_.data(), cam.width, cam.height, cam.width);
        if (r.crash || r.depth_score < floor) continue;
        const auto key = std::make_tuple(std::lround(std::floor(s.position.x() / config_.cell_m)),
                                         std::lround(std::floor(s.position.y() / config_.cell_m)),
                                         std::lround(std::floor(s.position.z() / config_.cell_m)),
                                         std::lround(std::floor((s.yaw_rad + M_PI) * 180.0 / M_PI / config_.yaw_sector_deg)));
        // Ranked by how open the whole view is (the mean clipped depth), not only its centre: a
        // state with room on its sides can still turn.
        double open = 0.0;
        for (const float d : plan_depth_) open += std::isfinite(d) ? std::min<double>(d, thresh) : thresh;
        const Node child{StartPose{s.position, s.yaw_rad, 0.0}, i, a, open / plan_depth_.size()};
        auto it = best.find(key);
        if (it == best.end()) best.emplace(key, child);
        else if (child.open > it->second.open) it->second = child;
      }
    }
    if (best.empty()) break;
    std::vector<Node> next;
    next.reserve(best.size());
    for (auto& kv : best) next.push_back(kv.second);
    // The most open first; ties in the map's order, so the search is deterministic.
    std::stable_sort(next.begin(), next.end(), [](const Node& x, const Node& y) { return x.open > y.open; });
    if (static_cast<int>(next.size()) > config_.beam_width) next.resize(config_.beam_width);
    levels.push_back(std::move(next));
  }
  // The line to the best state of the last level.
  std::vector<int> actions(levels.size() - 1);
  int index = 0;
  for (size_t l = levels.size() - 1; l > 0; --l) {
    actions[l - 1] = levels[l][index].action;
    index = levels[l][index].parent;
  }
  return replay(start, actions);  // its planned_steps: the line's length
}

}  // namespace uav_dqn::sim
