// export_policy: a training run's policy as a file of its own, for flying it elsewhere.
//   rosrun uav_dqn export_policy RUN/checkpoint.pt OUT.pt [--float32]
// Writes OUT.pt (the online network, weights in bfloat16 unless --float32: half the size) and
// OUT's directory's algorithm.yaml and training.yaml (the run's, from beside the checkpoint) and the
// camera preset it was trained with (config/camera/NAME.yaml as camera_NAME.yaml: policy_node
// crops a wider camera to its view), atomically.
// evaluate.launch flies it: checkpoint:=OUT.pt.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <yaml-cpp/yaml.h>

#include "common/atomic_file.h"
#include "learner/policy.h"

namespace fs = std::filesystem;
using namespace uav_dqn::learner;

int main(int argc, char** argv) {
  if (argc < 3 || argc > 4 || (argc == 4 && std::string(argv[3]) != "--float32")) {
    std::fprintf(stderr, "usage: export_policy RUN/checkpoint.pt OUT.pt [--float32]\n");
    return 2;
  }
  try {
    const fs::path checkpoint = argv[1], out = fs::absolute(argv[2]);
    const fs::path algorithm = checkpoint.parent_path() / "algorithm.yaml";
    LearnerConfig config = loadLearnerConfig(algorithm.string());
    Policy policy(config.network, 0);
    policy.loadCheckpointWeights(checkpoint.string());  // the online network alone, not the replay
    const std::string bytes = policy.exportWeights(config.name, argc == 3);
    fs::create_directories(out.parent_path());
    uav_dqn::writeFileAtomically(out.string(), bytes);
    // The run's side files beside the policy: its algorithm (required) and how it was trained
    // (camera, looks, world; written by the learner), so that a flight can say when it differs.
    const fs::path yaml_out = out.parent_path() / "algorithm.yaml";
    std::vector<std::pair<fs::path, fs::path>> files;
    for (const char* name : {"algorithm.yaml", "training.yaml"})
      files.emplace_back(checkpoint.parent_path() / name, out.parent_path() / name);
    if (fs::exists(checkpoint.parent_path() / "training.yaml")) {
      const YAML::Node t = YAML::LoadFile((checkpoint.parent_path() / "training.yaml").string());
      if (t["camera"]) {
        const std::string camera = t["camera"].as<std::string>();
        const fs::path preset = fs::path(UAV_DQN_SOURCE_DIR) / "config" / "camera" / (camera + ".yaml");
        if (!fs::exists(preset)) throw std::runtime_error("the run's camera '" + camera + "' has no preset " + preset.string());
        files.emplace_back(preset, out.parent_path() / ("camera_" + camera + ".yaml"));
      }
    }
    for (const auto& [from, to] : files) {
      if (!fs::exists(from) || fs::absolute(to) == fs::absolute(from)) continue;
      std::ifstream in(from);
      std::stringstream text;
      text << in.rdbuf();
      uav_dqn::writeFileAtomically(to.string(), text.str());
    }
    std::printf("export_policy: %s (%s, %zu bytes, %s weights) and %s\n", out.c_str(), config.network.signature().c_str(),
                bytes.size(), argc == 3 ? "bfloat16" : "float32", yaml_out.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "export_policy: %s\n", e.what());
    return 1;
  }
  return 0;
}
