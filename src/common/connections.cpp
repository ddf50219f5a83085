#include "common/connections.h"

#include <algorithm>
#include <map>
#include <regex>
#include <stdexcept>

#include <ros/master.h>
#include <ros/names.h>
#include <ros/network.h>
#include <ros/param.h>
#include <ros/this_node.h>
#include <xmlrpcpp/XmlRpcClient.h>

namespace uav_dqn {
namespace {

XmlRpc::XmlRpcValue callerOnly() {
  XmlRpc::XmlRpcValue args;
  args[0] = ros::this_node::getName();
  return args;
}

// Each advertised topic's publisher nodes, from the master; empty if the master does not answer.
std::vector<std::pair<std::string, std::vector<std::string>>> publications() {
  XmlRpc::XmlRpcValue result, payload;
  std::vector<std::pair<std::string, std::vector<std::string>>> out;
  if (!ros::master::execute("getSystemState", callerOnly(), result, payload, false) || payload.size() < 1) return out;
  XmlRpc::XmlRpcValue& pubs = payload[0];
  for (int i = 0; i < pubs.size(); ++i) {
    std::vector<std::string> nodes;
    for (int j = 0; j < pubs[i][1].size(); ++j) nodes.push_back(pubs[i][1][j]);
    out.emplace_back(static_cast<std::string>(pubs[i][0]), nodes);
  }
  return out;
}

// Each outbound connection of `node` as (topic, subscriber node), by the node's own account;
// false if it does not answer.
bool outboundOf(const std::string& node, std::vector<std::pair<std::string, std::string>>& out) {
  XmlRpc::XmlRpcValue args = callerOnly(), result, payload;
  args[1] = node;
  std::string host;
  uint32_t port = 0;
  if (!ros::master::execute("lookupNode", args, result, payload, false) ||
      !ros::network::splitURI(static_cast<std::string>(payload), host, port))
    return false;
  XmlRpc::XmlRpcClient client(host.c_str(), static_cast<int>(port), "/");
  XmlRpc::XmlRpcValue info;
  const bool answered = client.execute("getBusInfo", callerOnly(), info);
  client.close();
  if (!answered || info.getType() != XmlRpc::XmlRpcValue::TypeArray || info.size() < 3 ||
      static_cast<int>(info[0]) != 1)
    return false;
  // Each connection: [id, the other node, direction ("o": outbound), transport, topic, ...].
  XmlRpc::XmlRpcValue& links = info[2];
  for (int i = 0; i < links.size(); ++i)
    if (links[i].size() >= 5 && static_cast<std::string>(links[i][2]) == "o")
      out.emplace_back(static_cast<std::string>(links[i][4]), static_cast<std::string>(links[i][1]));
  return true;
}

}  // namespace

std::vector<std::string> recordedTopics(const std::string& recorder) {
  std::vector<std::string> names;
  if (!ros::param::get(recorder + "/topics", names) || names.empty())
    throw std::runtime_error("no list of topics at " + recorder + "/topics: is " + recorder + " a run_recorder?");
  bool regex = true;  // run_recorder's default
  ros::param::get(recorder + "/regex", regex);
  const std::string ns = ros::names::parentNamespace(recorder);
  std::vector<std::regex> patterns;
  for (std::string& name : names)
    if (regex) patterns.emplace_back(name);
    else name = ros::names::resolve(ns, name);
  std::vector<std::string> out;
  for (const auto& [topic, nodes] : publications())
    if (regex ? std::any_of(patterns.begin(), patterns.end(), [&](const std::regex& r) { return std::regex_match(topic, r); })
              : std::find(names.begin(), names.end(), topic) != names.end())
      out.push_back(topic);
  return out;
}

std::string missingConnection(const std::string& subscriber, const std::vector<std::string>& topics) {
  const auto pubs = publications();
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> outbound;  // asked once per node
  for (const std::string& topic : topics) {
    const auto it = std::find_if(pubs.begin(), pubs.end(), [&](const auto& p) { return p.first == topic; });
    if (it == pubs.end() || it->second.empty()) return "nobody publishes " + topic + " yet";
    for (const std::string& node : it->second) {
      if (!outbound.count(node) && !outboundOf(node, outbound[node]))
        return node + " (publishing " + topic + ") does not answer getBusInfo";
      const auto& links = outbound[node];
      if (std::find(links.begin(), links.end(), std::make_pair(topic, subscriber)) == links.end())
        return node + " publishes " + topic + ", not yet to " + subscriber;
    }
  }
  return "";
}

}  // namespace uav_dqn
