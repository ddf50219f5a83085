// Run directories: their names (roslaunch cannot make timestamps, so the nodes that own a run make
// them) and what a policy's training.yaml beside its checkpoint says.
#pragma once

#include <ctime>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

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

// The camera preset a policy was trained with: `camera` of the training.yaml beside the checkpoint
// (the learner writes it, export_policy copies it). Empty when there is none or it names none;
// throws std::runtime_error naming the file when it is not readable.
inline std::string trainedCamera(const std::string& checkpoint) {
  const std::filesystem::path training = std::filesystem::path(checkpoint).parent_path() / "training.yaml";
  if (!std::filesystem::exists(training)) return "";
  try {
    const YAML::Node t = YAML::LoadFile(training.string());
    return t["camera"] ? t["camera"].as<std::string>() : "";
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(training.string() + " is not readable: " + e.what());
  }
}

}  // namespace uav_dqn
