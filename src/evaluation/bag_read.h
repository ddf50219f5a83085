// Reading a recorded bag, with the errors every tool gives (bag_eval, flight_steps, replay_node):
// the bag named, and what is wrong with it.
#pragma once

#include <functional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <rosbag/bag.h>
#include <rosbag/view.h>

namespace uav_dqn::evaluation {

// Opens `path` for reading; std::runtime_error if it cannot be read as a bag.
inline void openBag(rosbag::Bag& bag, const std::string& path) {
  try {
    bag.open(path, rosbag::bagmode::Read);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(path + ": cannot read the bag (truncated, still recording, or not a bag): " + e.what());
  }
}

// The agent namespace of a topic: "/uav0/action" -> "uav0"; "/action" -> "".
inline std::string agentOf(const std::string& topic) {
  const size_t first = topic.find_first_not_of('/');
  const size_t slash = topic.find('/', first);
  return first == std::string::npos || slash == std::string::npos ? "" : topic.substr(first, slash - first);
}

// The topics of `bag` that carry `datatype` (e.g. "uav_dqn/EpisodeStats").
inline std::set<std::string> topicsOf(const rosbag::Bag& bag, const std::string& datatype) {
  std::set<std::string> topics;
  for (const rosbag::ConnectionInfo* c : rosbag::View(bag).getConnections())
    if (c->datatype == datatype) topics.insert(c->topic);
  return topics;
}

// Every message of the bag at `path` in time order, after checking that each of `datatypes` has a
// topic in it (`hint` says which topics to record); std::runtime_error naming the bag otherwise, or
// if the bag is damaged part way.
inline void forEachMessage(const std::string& path, const std::vector<std::string>& datatypes, const std::string& hint,
                           const std::function<void(const rosbag::MessageInstance&)>& each) {
  rosbag::Bag bag;
  openBag(bag, path);
  for (const std::string& t : datatypes)
    if (topicsOf(bag, t).empty()) throw std::runtime_error(path + ": the bag has no " + t + " topic (" + hint + ")");
  try {
    for (const rosbag::MessageInstance& m : rosbag::View(bag)) each(m);
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(path + ": the bag is damaged: " + e.what());
  }
}

}  // namespace uav_dqn::evaluation
