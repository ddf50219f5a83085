// The map-aware reference (sim/reach_planner.h): it flies far where a world allows it, stops where
// no action survives, and judges its flights by the same rule as a validation flight.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "sim/reach_planner.h"

using namespace uav_dqn::sim;

namespace {

// A closed room: walls, floor and ceiling 0.5 m thick around the free box [x_min, x_max] x
// [-half_width, half_width] x [0, 3], and a start at (0, 0, 1.5) facing +x.
World room(double x_min, double x_max, double half_width) {
  auto n = [](double v) { return std::to_string(v); };
  const std::string X0 = n(x_min - 0.5), x0 = n(x_min), W = n(half_width + 0.5), w = n(half_width);
  const std::string X1 = n(x_max + 0.5), x1 = n(x_max);
  auto box = [&](const std::string& lo, const std::string& hi) {
    return "  - {box: {min: [" + lo + "], max: [" + hi + "]}, material: m}\n";
  };
  return buildWorld(parseWorldYaml("name: room\nresolution_m: 0.1\n"
                                   "bounds: {min: [" + X0 + ", -" + W + ", -0.5], max: [" + X1 + ", " + W + ", 3.5]}\n"
                                   "starts: [{position: [0, 0, 1.5], yaw_deg: 0}]\n"
                                   "materials: {m: {color: [120, 120, 120]}}\nsolids:\n" +
                                       box(x1 + ", -" + W + ", -0.5", X1 + ", " + W + ", 3.5") +
                                       box(X0 + ", -" + W + ", -0.5", x0 + ", " + W + ", 3.5") +
                                       box(X0 + ", " + w + ", -0.5", X1 + ", " + W + ", 3.5") +
                                       box(X0 + ", -" + W + ", -0.5", X1 + ", -" + w + ", 3.5") +
                                       box(X0 + ", -" + W + ", -0.5", X1 + ", " + W + ", 0.0") +
                                       box(X0 + ", -" + W + ", 3.0", X1 + ", " + W + ", 3.5"),
                                   "room"));
}

SimConfig flightConfig() {
  SimConfig cfg;
  cfg.camera.width = 160, cfg.camera.height = 90;
  cfg.start_min_view_m = 0.0;
  return cfg;
}

const int kStraight = 12;  // climb 0, yaw 0 (ActionModel's default grid)

}  // namespace

TEST(ReachPlanner, ReplayEndsAtTheRewardsCrashDistance) {
  PlannerConfig p;
  ReachPlanner plan(room(-3.0, 3.0, 3.0), flightConfig(), p);
  const StartPose start = plan.flightSim().starts()[0];
  // Straight at the wall 3 m ahead: after 3 steps the camera (0.1 m ahead of the body) sees it at
  // 1.6 m, after 4 at 1.2 m, under the reward's 1.4 m (crash_threshold 0.07 of 20 m).
  const PlannedFlight f = plan.replay(start, std::vector<int>(10, kStraight));
  EXPECT_EQ(f.end, "crash");
  EXPECT_EQ(f.actions.size(), 4u);
  EXPECT_NEAR(f.distance_m, 1.6, 1e-6);
  const PlannedFlight short_line = plan.replay(start, {kStraight, kStraight});
  EXPECT_EQ(short_line.end, "no action");
  EXPECT_NEAR(short_line.distance_m, 0.8, 1e-6);
}

TEST(ReachPlanner, FliesToTheCapWhereTheRoomLetsItCircle) {
  PlannerConfig p;
  p.distance_cap_m = 20.0;
  // 8 x 8 m: room for the tightest turn's circle (about 2.2 m across) and the 1.4 m view ahead
  // (in 6 x 6 m no line from the centre gets onto such a circle without the view falling under it).
  ReachPlanner plan(room(-4.0, 4.0, 4.0), flightConfig(), p);
  const StartPose start = plan.flightSim().starts()[0];
  const PlannedFlight f = plan.fly(start);
  EXPECT_EQ(f.end, "distance cap");
  EXPECT_GE(f.distance_m, 20.0);
  EXPECT_LE(f.distance_m, 20.4 + 1e-6);
  EXPECT_LE(f.actions.size(), 51u);
  // The line it reports is a flight: flown again it ends the same way.
  const PlannedFlight again = plan.replay(start, f.actions);
  EXPECT_EQ(again.end, "distance cap");
  EXPECT_EQ(again.actions, f.actions);
}

TEST(ReachPlanner, StopsInADeadEndWhereNoActionSurvives) {
  // A corridor 1.2 m wide closed 3 m ahead and 0.5 m behind: too narrow to turn (the tightest
  // turn needs about 2.2 m), so every line crashes within a few steps.
  PlannerConfig p;
  p.crash_margin = 0.0;    // judged as the flights are ...
  p.plan_width = 160;      // ... with the flight camera itself
  const SimConfig cfg = flightConfig();
  ReachPlanner plan(room(-0.5, 3.0, 0.6), cfg, p);
  const StartPose start = plan.flightSim().starts()[0];
  const PlannedFlight f = plan.fly(start);
  EXPECT_EQ(f.end, "no action");
  EXPECT_LT(f.distance_m, 3.0);
  EXPECT_GE(f.distance_m, 1.2);  // it flies at least as far as the straight line that crashes at 1.6 m, less its last step
  // It searched every action: each one more ends the flight.
  for (int a = 0; a < cfg.actions.size(); ++a) {
    std::vector<int> longer = f.actions;
    longer.push_back(a);
    const std::string end = plan.replay(start, longer).end;
    EXPECT_TRUE(end == "crash" || end == "collision") << "action " << a << ": " << end;
  }
}

TEST(ReachPlanner, RefusesABadConfigurationAndABlockedStart) {
  PlannerConfig p;
  p.beam_width = 0;
  EXPECT_THROW(ReachPlanner(room(-3.0, 3.0, 3.0), flightConfig(), p), std::invalid_argument);
  p = PlannerConfig{};
  p.distance_cap_m = 0.0;
  EXPECT_THROW(ReachPlanner(room(-3.0, 3.0, 3.0), flightConfig(), p), std::invalid_argument);
  ReachPlanner plan(room(-3.0, 3.0, 3.0), flightConfig(), PlannerConfig{});
  EXPECT_THROW(plan.fly(StartPose{Eigen::Vector3d(3.2, 0, 1.5), 0.0, 0.0}), std::invalid_argument);  // in the wall
}
