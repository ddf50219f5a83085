// Sets of worlds and the generator's families: the set's syntax and draws, the simulator's switch
// between worlds (the same worlds and starts whether a world was built ahead or on demand), the
// refusal of a broken world, and every family's worlds passing the simulator's checks.
#include <gtest/gtest.h>

#include <map>
#include <set>

#include <yaml-cpp/yaml.h>

#include "sim/simulator.h"

using namespace uav_dqn::sim;

namespace {

const std::string kWorlds = std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds";

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const WorldError& e) {
    return e.what();
  }
  return "(no error)";
}

WorldLoader loader() {
  return [](const std::string& arg) { return loadWorld(arg, kWorlds); };
}

SimConfig smallCamera() {
  SimConfig c;  // 103x103: the tests build many worlds
  c.world_block_episodes = 2;
  return c;
}

}  // namespace

TEST(WorldSet, ParsesItemsAndRanges) {
  const WorldSet set("long_corridor  corridor:10-14 hall:3\tcompact_living_room");
  EXPECT_EQ(set.size(), 8u);
  EXPECT_EQ(set.at(0), "long_corridor");
  EXPECT_EQ(set.at(1), "corridor:10");
  EXPECT_EQ(set.at(5), "corridor:14");
  EXPECT_EQ(set.at(6), "hall:3");
  EXPECT_EQ(set.at(7), "compact_living_room");
  EXPECT_EQ(set.named(), (std::vector<std::string>{"long_corridor", "hall:3", "compact_living_room"}));
  EXPECT_TRUE(WorldSet("random:7").single());
  EXPECT_NE(errorOf([] { WorldSet("  "); }).find("names no world"), std::string::npos);
  EXPECT_NE(errorOf([] { WorldSet("corridor:5-3"); }).find("'corridor:5-3' is not FAMILY:FIRST-LAST"), std::string::npos);
  EXPECT_NE(errorOf([] { WorldSet("corridor:1-x"); }).find("'corridor:1-x'"), std::string::npos);
  EXPECT_NE(errorOf([] { WorldSet("attic:0-9"); }).find("unknown family 'attic'"), std::string::npos);
  EXPECT_NE(errorOf([] { loadWorld("attic:3", kWorlds); }).find("unknown family 'attic'"), std::string::npos);
}

// draw(seed, block): a function of both alone, every item about equally often, range seeds inside
// the range and spread over it.
TEST(WorldSet, DrawsAreSeededAndUniformOverItems) {
  const WorldSet set("a b corridor:100-199 hall:0-999999");
  std::map<std::string, int> per_item;
  std::set<std::string> corridors;
  for (uint64_t b = 0; b < 4000; ++b) {
    const std::string w = set.draw(7, b);
    EXPECT_EQ(w, set.draw(7, b));
    const std::string item = w.substr(0, w.find(':'));
    ++per_item[item];
    if (item == "corridor") {
      const int seed = std::stoi(w.substr(9));
      EXPECT_TRUE(seed >= 100 && seed <= 199) << w;
      corridors.insert(w);
    }
  }
  for (const char* item : {"a", "b", "corridor", "hall"}) EXPECT_NEAR(per_item[item], 1000, 150) << item;
  EXPECT_GT(corridors.size(), 90u);  // ~1000 draws of 100 seeds
  int same = 0;
  for (uint64_t b = 0; b < 200; ++b) same += set.draw(7, b) == set.draw(8, b);
  EXPECT_LT(same, 120);  // another seed, another sequence (a and b alone agree half the time)
}

// Blocks of world_block_episodes draws fly one world; cycle order walks the set; a simulator that
// built the next world ahead flies exactly what one building everything on demand flies.
TEST(WorldSet, SimulatorSwitchesWorldsPerBlockAndPrefetchChangesNothing) {
  const WorldSet set("corridor:0-1 hall:0 office:0");
  SimConfig cycle = smallCamera();
  cycle.world_cycle = true;
  Simulator sim(set, loader(), cycle);
  EXPECT_EQ(sim.worldArg(), "corridor:0");
  const std::vector<std::string> expected{"corridor:0", "corridor:0", "corridor:1", "corridor:1",
                                          "hall:0",     "hall:0",     "office:0",   "office:0", "corridor:0"};
  for (uint64_t d = 0; d < expected.size(); ++d) {
    sim.resetDrawn(d);
    EXPECT_EQ(sim.worldArg(), expected[d]) << "draw " << d;
    EXPECT_EQ(sim.world().name, expected[d].substr(0, expected[d].find(':')) + "_" + expected[d].substr(expected[d].find(':') + 1));
    sim.step(12);  // straight on: it flies in the new world
    EXPECT_EQ(sim.state().step, 1u);
  }
  EXPECT_EQ(sim.worldChanges(), 4u);

  // Random order, seeded: the same draws give the same worlds and starts with a cache of one world
  // (every switch built again, ahead or on demand) and with the default cache.
  SimConfig a = smallCamera(), b = smallCamera();
  a.seed = b.seed = 3;
  b.world_cache = 1;
  Simulator sa(set, loader(), a), sb(set, loader(), b);
  std::set<std::string> seen;
  for (uint64_t d : {0, 1, 2, 3, 4, 5, 6, 7, 20, 21, 9, 8}) {
    sa.resetDrawn(d), sb.resetDrawn(d);
    EXPECT_EQ(sa.worldArg(), sb.worldArg()) << "draw " << d;
    EXPECT_EQ(sa.worldArg(), sa.worldFor(d));
    EXPECT_TRUE(sa.state().position.isApprox(sb.state().position)) << "draw " << d;
    EXPECT_DOUBLE_EQ(sa.state().yaw_rad, sb.state().yaw_rad);
    EXPECT_DOUBLE_EQ(sa.reach(), sb.reach());
    seen.insert(sa.worldArg());
  }
  EXPECT_GE(seen.size(), 2u);
}

// A world of a range that fails its checks is skipped, deterministically and by name; a named
// world that fails stops the start with its own message.
TEST(WorldSet, BrokenWorldsAreSkippedOrStopTheStart) {
  const WorldLoader flaky = [](const std::string& arg) {
    if (arg == "corridor:1") throw WorldError("world 'corridor:1': broken on purpose");
    return loadWorld(arg, kWorlds);
  };
  SimConfig cycle = smallCamera();
  cycle.world_cycle = true;
  Simulator sim(WorldSet("corridor:0-2"), flaky, cycle);
  sim.resetDrawn(0);
  EXPECT_EQ(sim.worldArg(), "corridor:0");
  sim.resetDrawn(2);  // block 1: corridor:1 is refused, the next of the cycle flies
  EXPECT_EQ(sim.worldArg(), "corridor:2");
  ASSERT_EQ(sim.skippedWorlds().size(), 1u);
  EXPECT_EQ(sim.skippedWorlds()[0].first, "corridor:1");
  EXPECT_NE(sim.skippedWorlds()[0].second.find("broken on purpose"), std::string::npos);
  EXPECT_EQ(sim.worldFor(3), "corridor:2");
  EXPECT_NE(errorOf([&] { Simulator(WorldSet("corridor:0 long_corridor nowhere"), loader(), smallCamera()); })
                .find("world 'nowhere': not an embedded world"),
            std::string::npos);
}

// Every family: seeded (the same YAML for a seed, another for the next), and its worlds pass the
// simulator's checks (free starts that see 2 m ahead); a corridor's starts know a reach that
// shrinks along it; mixed:N is one of the four families' worlds N.
TEST(WorldSet, EveryFamilyIsSeededAndItsWorldsPassTheChecks) {
  for (const std::string family : {"rooms", "corridor", "hall", "office"}) {
    EXPECT_EQ(worldToYaml(generateFamily(family, 4)), worldToYaml(generateFamily(family, 4))) << family;
    EXPECT_NE(worldToYaml(generateFamily(family, 4)), worldToYaml(generateFamily(family, 5))) << family;
    for (uint64_t seed = 0; seed < 3; ++seed) {
      SCOPED_TRACE(family + ":" + std::to_string(seed));
      const WorldSpec spec = generateFamily(family, seed);
      EXPECT_GE(spec.starts.size(), family == "corridor" ? 1u : 4u);
      SimConfig pedra;
      pedra.camera.width = 320, pedra.camera.height = 180;  // the camera that trains and flies the benchmark
      Simulator sim(buildWorld(spec), pedra);  // throws for a blocked or walled-in start
      EXPECT_EQ(sim.starts().size(), spec.starts.size());
    }
  }
  int corridors_with_an_end = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const WorldSpec c = generateFamily("corridor", seed);
    if (c.starts.front().reach_m == 0) continue;  // a loop
    ++corridors_with_an_end;
    for (size_t i = 1; i < c.starts.size(); ++i) EXPECT_LT(c.starts[i].reach_m, c.starts[i - 1].reach_m) << seed;
    EXPECT_GT(c.starts.back().reach_m, 1.0);
  }
  EXPECT_GE(corridors_with_an_end, 5);
  std::set<std::string> kinds;
  for (uint64_t seed = 0; seed < 12; ++seed) {
    const std::string name = generateFamily("mixed", seed).name;
    kinds.insert(name.substr(0, name.find('_')));
    bool matches = false;
    for (const std::string family : {"rooms", "corridor", "hall", "office"})
      matches |= worldToYaml(generateFamily(family, seed)) == worldToYaml(generateFamily("mixed", seed));
    EXPECT_TRUE(matches) << "mixed:" << seed;
  }
  EXPECT_GE(kinds.size(), 3u);
}

// The benchmark suite pins its generated worlds: when the generator changes any of them, this
// fails (and experiment.py benchmark refuses to fly), so that a figure never changes its meaning silently.
TEST(WorldSet, TheBenchmarkSuitesWorldsAreTheGeneratorsWorlds) {
  const YAML::Node suite = YAML::LoadFile(std::string(UAV_DQN_SOURCE_DIR) + "/config/benchmark/suite.yaml");
  EXPECT_EQ(suite["generator_version"].as<int>(), kGeneratorVersion)
      << "the generator's version changed: make a new suite (name and digests) for it";
  for (const char* range : {"selection", "test"})
    for (const auto& family : suite["families"]) {
      const std::string set = family.as<std::string>() + ":" + suite["ranges"][range].as<std::string>();
      char digest[17];
      std::snprintf(digest, sizeof digest, "%016llx", static_cast<unsigned long long>(generatedDigest(WorldSet(set))));
      EXPECT_EQ(suite["digests"][range][family.as<std::string>()].as<std::string>(), digest) << set;
    }
  EXPECT_NE(errorOf([] { generatedDigest(WorldSet("long_corridor")); }).find("not a generated world"), std::string::npos);
  // The paper's worlds are pinned too: the first 16 hex digits of their file's SHA-256.
  for (const auto& world : suite["worlds"]) {
    const std::string name = world.as<std::string>();
    const std::string cmd = "sha256sum " + std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds/" + name + ".yaml";
    FILE* p = popen(cmd.c_str(), "r");
    char buf[17] = {0};
    ASSERT_TRUE(p && std::fread(buf, 1, 16, p) == 16) << cmd;
    pclose(p);
    ASSERT_TRUE(suite["world_digests"][name]) << "suite.yaml pins no digest for " << name;
    EXPECT_EQ(suite["world_digests"][name].as<std::string>(), std::string(buf)) << name << " changed: make a new suite";
  }
}
