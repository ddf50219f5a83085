// Whether a subscriber is connected to a topic's publishers, as the publishers see it: a message
// published once that holds reaches the subscriber. A publisher's own count of subscribers says
// this only for its own topics, and the master's registry says only that the subscriber asked, not
// that the connection is up; this asks every publisher node for its connections (the XML-RPC
// getBusInfo that `rosnode info` reads). For an evaluation that must record its first flight whole.
#pragma once

#include <string>
#include <vector>

namespace uav_dqn {

// The topics advertised now that the rosbag recorder `recorder` (a node's resolved name) records:
// those of its ~topics (names resolved in its namespace, or regular expressions where its ~regex is
// true, run_recorder's default). Throws std::runtime_error when `recorder` has no ~topics list.
std::vector<std::string> recordedTopics(const std::string& recorder);

// What is still missing for `subscriber` (a node's resolved name) to receive every message published
// from now on on each of `topics` (resolved names): "" when nothing is, else e.g. "/uav0/sim publishes
// /uav0/step_info, not yet to /run_recorder" or "nobody publishes /uav0/reward yet".
std::string missingConnection(const std::string& subscriber, const std::vector<std::string>& topics);

}  // namespace uav_dqn
