// A map-aware reference for validation flights, free of ROS: a planner that knows the world (it
// flies the simulator itself ahead of the drone) and picks the sim's discrete actions to fly as far
// as it can under a flight's end rules: a collision (or the bounds), and the reward's crash (the
// central view of the frame after an action under crash_threshold). Not a policy a drone could
// fly: an upper reference that says whether long flights exist in a world from given starts.
//
// The search is a beam over steps: every state of the beam tries every action; a child survives
// when it neither collides nor crashes, judged with a cheap planning camera (the flight camera's
// field of view at plan_width pixels) and a margin above the crash threshold; the beam keeps the
// child with the most open view (the mean depth of its whole image, clipped as the reward clips
// it: room to turn, not only ahead) per cell (cell_m, yaw_sector_deg) and of those the beam_width
// most open. The longest surviving line is then flown again with the flight camera and the
// exact rule (no margin): the distance reported is that flight's.
#pragma once

#include <string>
#include <vector>

#include "sim/simulator.h"

namespace uav_dqn::sim {

struct PlannerConfig {
  int beam_width = 64;
  double cell_m = 0.5;
  double yaw_sector_deg = 30.0;
  int plan_width = 32;        // the planning camera's width (its height keeps the flight camera's aspect)
  double crash_margin = 0.15; // the plan keeps the central view this fraction above the crash threshold
  double distance_cap_m = 100.0;
  int max_steps = 2000;       // evaluate.launch's max_episode_steps

  void validate() const;  // throws std::invalid_argument naming the bad field
};

struct PlannedFlight {
  std::vector<int> actions;  // the flown line, in order
  int planned_steps = 0;     // how far the plan got (before it was flown with the flight camera)
  double distance_m = 0.0;   // flown with the flight camera and the exact rule
  double spread_m = 0.0;     // the farthest it got from its start (straight line): circling in one place or a tour
  std::vector<Eigen::Vector3d> path;  // the start, then the position after each action (world frame)
  std::string end;           // "distance cap", "crash", "collision", "timeout" or "no action" (the plan ended first)
};

class ReachPlanner {
 public:
  // world: the world to fly; flight: the evaluation's simulator configuration (camera, reward,
  // body, actions). Throws std::invalid_argument for a bad configuration, WorldError for a world
  // the simulator refuses.
  ReachPlanner(const World& world, const SimConfig& flight, PlannerConfig config);

  // Plans and flies one flight from `start`; the start itself must be free (else
  // std::invalid_argument).
  PlannedFlight fly(const StartPose& start);
  // Flies a given line of actions from `start` with the flight camera and the exact rule (fly()'s
  // last part; a test's reference). Stops at the first end.
  PlannedFlight replay(const StartPose& start, const std::vector<int>& actions);
  // The simulator with the flight camera (its drawStart gives a validation flight's start).
  const Simulator& flightSim() const { return flight_; }

 private:
  PlannerConfig config_;
  Simulator plan_;    // the planning camera
  Simulator flight_;  // the flight camera
  reward::DepthReward reward_;
  std::vector<float> plan_depth_, flight_depth_;
};

}  // namespace uav_dqn::sim
