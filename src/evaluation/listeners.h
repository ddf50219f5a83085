// What an evaluation waits for before its first flight (evaluate.launch), so that a flight that
// ends at once is whole in the bag and in flights.csv: the run's recorder connected to every topic
// it records, and episode_stats heard by the report (flight_report) and, when it records them, by
// the recorder. And what a policy's training says about the flight: a camera other than its
// training's changes every image it sees. The actor asks both before it flies.
#pragma once

#include <string>

#include <ros/ros.h>

namespace uav_dqn::evaluation {

struct Listeners {
  std::string recorder;             // the recorder node's resolved name (evaluate.launch: /run_recorder); empty: none
  int episode_stats_listeners = 0;  // subscribers of episode_stats besides the recorder (flight_report)

  // From a node's ~recorder and ~episode_stats_listeners (names resolved in nh's namespace).
  static Listeners fromParams(const ros::NodeHandle& private_nh, const ros::NodeHandle& nh);
  // "" when every listener is connected, else what is missing ("/run_recorder: ..." or "1 of the 2
  // expected subscribers of /uav0/episode_stats"). Throws std::runtime_error when the recorder has
  // no ~topics list to read.
  std::string missing(const ros::Publisher& episode_stats) const;
};

// What a flight with camera preset `camera` should say about the policy at `checkpoint` (its
// training.yaml): nothing ("" and false) when they match or no camera is named; a note (false)
// when the training's camera is not known; a warning (true) when it differs.
struct CameraNote {
  std::string text;
  bool warning = false;
};
CameraNote cameraNote(const std::string& checkpoint, const std::string& camera);

}  // namespace uav_dqn::evaluation
