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

// A key of the training.yaml beside a checkpoint (the learner writes it, export_policy copies it):
// its value; `absent` when the file names none; empty when there is no file. Throws
// std::runtime_error naming the file when it is not readable.
inline std::string trainingField(const std::string& checkpoint, const std::string& key, const std::string& absent) {
  const std::filesystem::path training = std::filesystem::path(checkpoint).parent_path() / "training.yaml";
  if (!std::filesystem::exists(training)) return "";
  try {
    const YAML::Node t = YAML::LoadFile(training.string());
    return t[key] ? t[key].as<std::string>() : absent;
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(training.string() + " is not readable: " + e.what());
  }
}

// The camera preset a policy was trained with (config/camera); empty when not known.
inline std::string trainedCamera(const std::string& checkpoint) { return trainingField(checkpoint, "camera", ""); }

// The action grid a policy was trained with (config/actions): a training.yaml without `actions`
// is from before the presets, when every training flew PEDRA's grid; empty without a training.yaml.
inline std::string trainedActions(const std::string& checkpoint) {
  return trainingField(checkpoint, "actions", "pedra");
}

// Why the policy at `checkpoint` must not fly with the action preset `flown` (an action index is
// another move in another grid); empty when they match or either is not known.
inline std::string actionsMismatch(const std::string& checkpoint, const std::string& flown) {
  if (flown.empty()) return "";
  const std::string trained = trainedActions(checkpoint);
  if (trained.empty() || trained == flown) return "";
  return "the policy " + checkpoint + " was trained with actions:=" + trained + " and would fly with actions:=" + flown +
         ": each of its outputs is another move in that grid (fly it with actions:=" + trained + ")";
}

}  // namespace uav_dqn
