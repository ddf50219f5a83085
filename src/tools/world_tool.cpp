// world_tool: inspect, generate and convert worlds without ROS.
//   world_tool info WORLD              what the world holds
//   world_tool save-ot WORLD OUT.ot    the world's OctoMap, for octovis
//   world_tool generate SEED OUT.yaml  a random indoor world as YAML
// WORLD: an embedded name, random:<seed>, a .yaml, .bt or .ot file.
#include <cstdio>
#include <fstream>
#include <string>

#include "sim/simulator.h"

using namespace uav_dqn::sim;

int main(int argc, char** argv) {
  const std::string usage =
      "usage: world_tool info WORLD | save-ot WORLD OUT.ot | generate SEED OUT.yaml [--worlds DIR]\n";
  std::string dir = std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds";
  std::vector<std::string> args;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--worlds" && i + 1 < argc) dir = argv[++i];
    else args.push_back(argv[i]);
  }
  try {
    if (args.size() == 2 && args[0] == "info") {
      Simulator sim(loadWorld(args[1], dir), SimConfig{});
      const World& w = sim.world();
      std::printf("world %s: resolution %.3f m, %zu octree leaves, %zu face rectangles, grid %dx%dx%d, %zu starts\n",
                  w.name.c_str(), w.tree->getResolution(), w.tree->getNumLeafNodes(), sim.mesh().rects.size(),
                  sim.mesh().grid.dims[0], sim.mesh().grid.dims[1], sim.mesh().grid.dims[2], sim.starts().size());
      return 0;
    }
    if (args.size() == 3 && args[0] == "save-ot") {
      saveOctree(*loadWorld(args[1], dir).tree, args[2]);
      std::printf("saved %s\n", args[2].c_str());
      return 0;
    }
    if (args.size() == 3 && args[0] == "generate") {
      const WorldSpec spec = generateWorld(GeneratorConfig{}, std::stoull(args[1]));
      const std::string tmp = args[2] + ".tmp";
      std::ofstream(tmp) << worldToYaml(spec);
      if (std::rename(tmp.c_str(), args[2].c_str()) != 0) throw WorldError(args[2] + ": cannot write");
      std::printf("wrote %s (%zu solids)\n", args[2].c_str(), spec.solids.size());
      return 0;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "world_tool: %s\n", e.what());
    return 1;
  }
  std::fprintf(stderr, "%s", usage.c_str());
  return 2;
}
