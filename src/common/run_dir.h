// Names of run directories: roslaunch cannot make timestamps, so the nodes that own a run make them.
#pragma once

#include <ctime>
#include <filesystem>
#include <string>

namespace uav_dqn {

// Local time as YYYYmmdd-HHMMSS.
inline std::string timestamp() {
  const std::time_t t = std::time(nullptr);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y%m%d-%H%M%S", std::localtime(&t));
  return buf;
}

// base/name, or base/name_1, base/name_2, ... when that exists already.
inline std::string freshDirectory(const std::string& base, const std::string& name) {
  std::string dir = base + "/" + name;
  for (int i = 1; std::filesystem::exists(dir); ++i) dir = base + "/" + name + "_" + std::to_string(i);
  return dir;
}

}  // namespace uav_dqn
