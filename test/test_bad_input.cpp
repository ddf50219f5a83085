// Bad input, table-driven: every case must end in a clear error that names what is wrong (the
// expected words), never a crash, and nothing half-written. Worlds and scans, images, actions and
// resets, configurations, checkpoints and policies, bags, and a full disk. Prints the count.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <rosbag/bag.h>
#include <sensor_msgs/image_encodings.h>
#include <signal.h>
#include <std_msgs/String.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "file_text.h"
#include "actor/actor_ros.h"
#include "common/depth_image.h"
#include "learner/dqn.h"
#include "reward/reward_ros.h"
#include "sim/simulator.h"

namespace fs = std::filesystem;
using namespace uav_dqn;

namespace {

const std::string kWorlds = std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds";
const std::string kTiny = std::string(UAV_DQN_SOURCE_DIR) + "/test/config/tiny.yaml";

struct Case {
  std::string group, name;
  std::function<void()> run;  // must throw
  std::string expect;         // words the error must contain
};

// A minimal valid world, with one key replaced.
std::string world(const std::string& replace_from = "", const std::string& replace_to = "") {
  std::string w = R"(name: t
resolution_m: 0.1
bounds: {min: [-5, -5, -1], max: [5, 5, 3]}
starts: [{position: [0, 0, 1], yaw_deg: 0}]
materials: {m: {color: [100, 100, 100]}}
solids: [{box: {min: [4, -5, -1], max: [4.5, 5, 3]}, material: m}]
)";
  if (!replace_from.empty()) {
    const size_t at = w.find(replace_from);
    if (at == std::string::npos) throw std::logic_error("test world has no '" + replace_from + "'");
    w.replace(at, replace_from.size(), replace_to);
  }
  return w;
}

fs::path scratch() {
  static const fs::path d = fs::temp_directory_path() / ("uav_dqn_bad_input_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d;
}

fs::path writeFile(const std::string& name, const std::string& bytes) {
  const fs::path p = scratch() / name;
  std::ofstream(p, std::ios::binary) << bytes;
  return p;
}

sensor_msgs::Image image(const std::string& encoding, int w, int h, int bytes_per_px) {
  sensor_msgs::Image img;
  img.encoding = encoding;
  img.width = w, img.height = h, img.step = w * bytes_per_px;
  img.is_bigendian = __BYTE_ORDER__ == __ORDER_BIG_ENDIAN__;
  img.data.assign(static_cast<size_t>(img.step) * h, 0);
  return img;
}

void expectProblem(const std::string& problem) {
  if (!problem.empty()) throw std::runtime_error(problem);
}

sim::Simulator corridor() { return sim::Simulator(sim::loadWorld("long_corridor", kWorlds), sim::SimConfig{}); }

std::string bagEval(const std::string& args) {
  std::string out;
  FILE* p = popen((std::string(UAV_DQN_BAG_EVAL) + " " + args + " 2>&1").c_str(), "r");
  char buf[512];
  while (std::fgets(buf, sizeof(buf), p)) out += buf;
  if (WEXITSTATUS(pclose(p)) == 0) return "";
  return out;
}

// Runs f with files limited to `bytes` (writes beyond fail with EFBIG: a full disk for this process).
void withFullDisk(size_t bytes, const std::function<void()>& f) {
  rlimit old{};
  getrlimit(RLIMIT_FSIZE, &old);
  signal(SIGXFSZ, SIG_IGN);
  rlimit small = old;
  small.rlim_cur = bytes;
  setrlimit(RLIMIT_FSIZE, &small);
  try {
    f();
  } catch (...) {
    setrlimit(RLIMIT_FSIZE, &old);
    throw;
  }
  setrlimit(RLIMIT_FSIZE, &old);
}

std::vector<Case> cases() {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<Case> c;
  auto parse = [](const std::string& text) { return [text] { sim::buildWorld(sim::parseWorldYaml(text, "t")); }; };
  // ---- world YAML
  c.push_back({"world", "empty file", parse(""), "YAML map"});
  c.push_back({"world", "a list, not a map", parse("[1, 2]"), "YAML map"});
  c.push_back({"world", "broken YAML", parse("bounds: {min: [1, 2"), "line"});
  c.push_back({"world", "no solids", parse(world("solids: [{box: {min: [4, -5, -1], max: [4.5, 5, 3]}, material: m}]", "")),
               "missing 'solids'"});
  c.push_back({"world", "unknown material", parse(world("material: m}]", "material: steel}]")), "unknown material 'steel'"});
  c.push_back({"world", "bounds min above max", parse(world("max: [5, 5, 3]", "max: [-6, 5, 3]")), "bounds max must be greater"});
  c.push_back({"world", "resolution 0", parse(world("resolution_m: 0.1", "resolution_m: 0")), "resolution_m must be in"});
  c.push_back({"world", "huge resolution", parse(world("resolution_m: 0.1", "resolution_m: 50")), "resolution_m must be in"});
  c.push_back({"world", "NaN coordinate", parse(world("max: [4.5, 5, 3]", "max: [.nan, 5, 3]")), "not finite"});
  c.push_back({"world", "start outside the bounds", parse(world("position: [0, 0, 1]", "position: [0, 0, 9]")),
               "start 0 lies outside the bounds"});
  c.push_back({"world", "solid outside the bounds", parse(world("max: [4.5, 5, 3]", "max: [40, 5, 3]")),
               "solid 0 reaches outside the bounds"});
  c.push_back({"world", "solid thinner than a voxel", parse(world("max: [4.5, 5, 3]", "max: [4.04, 5, 3]")),
               "solid 0 (box, material 'm') holds no voxel"});
  c.push_back({"world", "unknown texture", parse(world("color: [100, 100, 100]}", "color: [100, 100, 100], texture: fur}")),
               "unknown texture 'fur'"});
  c.push_back({"world", "bounds beyond the OctoMap's range", parse(world("max: [5, 5, 3]", "max: [5e5, 5, 3]")),
               "exceed the OctoMap's extent"});
  c.push_back({"world", "start facing a wall", [] {
                 sim::Simulator(sim::buildWorld(sim::parseWorldYaml(world("position: [0, 0, 1]", "position: [3.5, 0, 1]"), "t")),
                                sim::SimConfig{});
               }, "sees only"});
  c.push_back({"world", "random:-1", [] { sim::loadWorld("random:-1", kWorlds); }, "non-negative integer"});
  c.push_back({"world", "missing world file", [] { sim::loadWorld("/nonexistent/w.yaml", kWorlds); }, "w.yaml"});
  // ---- scans
  c.push_back({"scan", "missing .bt", [] { sim::loadWorld((scratch() / "none.bt").string(), kWorlds); }, "does not exist"});
  c.push_back({"scan", "empty .bt", [] { sim::loadWorld(writeFile("empty.bt", "").string(), kWorlds); },
               "corrupt or empty .bt"});
  c.push_back({"scan", "wrong magic .ot", [] { sim::loadWorld(writeFile("magic.ot", "# not an octree\nhello\n").string(), kWorlds); },
               "corrupt or unsupported .ot"});
  c.push_back({"scan", "truncated .ot", [] {
                 const fs::path full = scratch() / "full.ot";
                 sim::saveOctree(*sim::loadWorld("compact_living_room", kWorlds).tree, full.string());
                 std::ifstream in(full, std::ios::binary);
                 const std::string bytes((std::istreambuf_iterator<char>(in)), {});
                 sim::loadWorld(writeFile("cut.ot", bytes.substr(0, bytes.size() * 2 / 3)).string(), kWorlds);
               }, "corrupt .ot file"});
  c.push_back({"scan", "unknown extension", [] { sim::loadOctomapFile(writeFile("x.pcd", "x").string()); },
               "unknown OctoMap extension"});
  // ---- images
  reward::RewardConfig rc;
  auto depthProblem = [rc](sensor_msgs::Image img) { return [img, rc] { expectProblem(RewardRos::checkImage(img, rc)); }; };
  auto rgbProblem = [](sensor_msgs::Image img) { return [img] { expectProblem(ActorRos::checkImage(img, 320, 180)); }; };
  const sensor_msgs::Image depth = image("32FC1", 320, 180, 4), rgb = image("rgb8", 320, 180, 3);
  {
    sensor_msgs::Image d = depth;
    d.encoding = "16UC1";
    c.push_back({"image", "depth of another encoding", depthProblem(d), "'16UC1' is not 32FC1"});
    d = depth, d.is_bigendian = !d.is_bigendian;
    c.push_back({"image", "depth, other byte order", depthProblem(d), "byte order"});
    d = depth, d.step = 100;
    c.push_back({"image", "depth step too small", depthProblem(d), "row step 100"});
    d = depth, d.data.resize(1000);
    c.push_back({"image", "depth data too short", depthProblem(d), "fewer than step x height"});
    d = image("32FC1", 0, 0, 4);
    c.push_back({"image", "empty depth image", depthProblem(d), "is empty"});
    // A depth camera's image as the actor and policy_node read it (common/depth_image.h).
    auto sensorDepthProblem = [](sensor_msgs::Image img) {
      return [img] { std::vector<float> m; expectProblem(depthInMetres(img, m)); };
    };
    d = image("mono8", 320, 180, 1);
    c.push_back({"image", "sensor depth of a camera encoding", sensorDepthProblem(d), "'mono8' is not a depth encoding"});
    d = image("16UC1", 320, 180, 2), d.data.resize(1000);
    c.push_back({"image", "sensor depth data too short", sensorDepthProblem(d), "holds 1000 bytes at step 640"});
    d = image("16UC1", 320, 180, 2), d.step = 300;
    c.push_back({"image", "sensor depth step too small", sensorDepthProblem(d), "bytes at step 300"});
    d = image("16UC1", 320, 180, 2), d.is_bigendian = 1;
    c.push_back({"image", "sensor depth, big-endian", sensorDepthProblem(d), "big-endian"});
    sensor_msgs::Image r = rgb;
    r.encoding = "bgr8";
    c.push_back({"image", "RGB of another encoding", rgbProblem(r), "'bgr8' is not rgb8"});
    r = image("rgb8", 103, 103, 3);
    c.push_back({"image", "RGB of another size", rgbProblem(r), "is not the camera's 320x180"});
    r = rgb, r.data.resize(99);
    c.push_back({"image", "RGB data too short", rgbProblem(r), "fewer than step x height"});
    r = image("rgb8", 0, 0, 3);
    c.push_back({"image", "empty RGB image", rgbProblem(r), "empty"});
  }
  // ---- actions and resets
  c.push_back({"action", "an action before the first reset", [] { corridor().step(12); }, "reset"});
  c.push_back({"action", "index out of range", [] {
                 auto s = corridor();
                 s.reset(0);
                 s.step(25);
               }, "out of range"});
  c.push_back({"action", "start index out of range", [] { corridor().reset(7); }, "out of range"});
  c.push_back({"action", "NaN reset pose", [nan] { corridor().resetTo({Eigen::Vector3d(nan, 0, 1), 0.0}); }, "not finite"});
  c.push_back({"action", "reset pose inside a wall", [] {
                 corridor().resetTo({Eigen::Vector3d(9.94, -2.3, 2.2), 0.0});
               }, "inside or touching an obstacle"});
  c.push_back({"action", "reset pose outside the bounds", [] { corridor().resetTo({Eigen::Vector3d(9.94, -0.95, 50), 0.0}); },
               "outside the world's bounds"});
  // ---- configurations (the sim's, the reward's, the algorithm's)
  c.push_back({"config", "camera outside the body", [] {
                 sim::SimConfig s;
                 s.camera_offset_m = {0.3, 0, 0};
                 s.validate();
               }, "inside the body sphere"});
  c.push_back({"config", "negative body radius", [] {
                 sim::SimConfig s;
                 s.body_radius_m = -1;
                 s.validate();
               }, "body_radius_m"});
  c.push_back({"config", "camera supersample 3", [] {
                 sim::SimConfig s;
                 s.camera.supersample = 3;
                 s.validate();
               }, "supersample must be 1 or 2"});
  c.push_back({"config", "randomisation range reversed", [] {
                 sim::SimConfig s;
                 s.randomization.exposure = {1.5, 0.5};
                 s.validate();
               }, "exposure must be [lo, hi]"});
  c.push_back({"config", "reward window fraction 0", [] {
                 reward::RewardConfig r;
                 r.window_width_fraction = 0;
                 reward::DepthReward{r};
               }, "window_width_fraction"});
  c.push_back({"config", "reward thresh NaN", [nan] {
                 reward::RewardConfig r;
                 r.thresh_m = nan;
                 reward::DepthReward{r};
               }, "thresh_m"});
  const std::string tiny = fileText(kTiny);
  auto algo = [tiny](const std::string& from, const std::string& to) {
    std::string t = tiny;
    t.replace(t.find(from), from.size(), to);
    return [t] { learner::parseLearnerConfig(t, "algo.yaml"); };
  };
  c.push_back({"config", "algorithm: unknown key", algo("learning_rate:", "learning_rat:"), "learning_rat"});
  c.push_back({"config", "algorithm: negative learning rate", algo("learning_rate: 1.0e-3", "learning_rate: -1"),
               "learning_rate"});
  c.push_back({"config", "algorithm: wrong type", algo("batch_size: 16", "batch_size: many"), "batch_size"});
  c.push_back({"config", "algorithm: NaN learning rate", algo("learning_rate: 1.0e-3", "learning_rate: .nan"),
               "learning_rate"});
  c.push_back({"config", "algorithm file missing", [] { learner::loadLearnerConfig("/nonexistent/algo.yaml"); },
               "/nonexistent/algo.yaml"});
  // ---- checkpoints and policies
  auto loadCheckpoint = [](const fs::path& p) {
    return [p] { learner::DqnLearner(learner::loadLearnerConfig(kTiny)).loadCheckpoint(p.string()); };
  };
  c.push_back({"checkpoint", "missing checkpoint", loadCheckpoint(scratch() / "none.pt"), "none.pt"});
  c.push_back({"checkpoint", "empty checkpoint", loadCheckpoint(writeFile("empty.pt", "")), "empty.pt"});
  c.push_back({"checkpoint", "corrupt checkpoint", loadCheckpoint(writeFile("garbage.pt", std::string(4096, 'x'))),
               "garbage.pt"});
  c.push_back({"checkpoint", "checkpoint of another architecture", [] {
                 learner::LearnerConfig other = learner::loadLearnerConfig(kTiny);
                 other.network.fc_units = 32;
                 const fs::path p = scratch() / "other.pt";
                 learner::DqnLearner(other).saveCheckpoint(p.string(), false);
                 learner::DqnLearner(learner::loadLearnerConfig(kTiny)).loadCheckpoint(p.string());
               }, "architecture"});
  c.push_back({"checkpoint", "corrupt policy file", [] {
                 learner::Policy(learner::loadLearnerConfig(kTiny).network, 0).loadWeights("not a policy");
               }, "policy"});
  // ---- bags
  c.push_back({"bag", "missing bag", [] { expectProblem(bagEval((scratch() / "none.bag").string())); }, "no such bag"});
  c.push_back({"bag", "not a bag", [] { expectProblem(bagEval(writeFile("text.bag", "hello").string())); },
               "cannot read the bag"});
  c.push_back({"bag", "foreign bag (no episode stats)", [] {
                 const fs::path p = scratch() / "foreign.bag";
                 {
                   rosbag::Bag bag(p.string(), rosbag::bagmode::Write);
                   std_msgs::String s;
                   s.data = "x";
                   bag.write("/chatter", ros::Time(1.0), s);
                 }
                 expectProblem(bagEval(p.string()));
               }, "no uav_dqn/EpisodeStats topic"});
  c.push_back({"bag", "truncated bag", [] {
                 const fs::path p = scratch() / "long.bag";
                 {
                   rosbag::Bag bag(p.string(), rosbag::bagmode::Write);
                   std_msgs::String s;
                   s.data = std::string(1000, 'x');
                   for (int i = 0; i < 200; ++i) bag.write("/chatter", ros::Time(1.0 + i), s);
                 }
                 std::ifstream in(p, std::ios::binary);
                 const std::string bytes((std::istreambuf_iterator<char>(in)), {});
                 expectProblem(bagEval(writeFile("cut.bag", bytes.substr(0, bytes.size() / 2)).string()));
               }, "cut.bag"});
  // ---- a full disk: the write fails with a message, the last good file survives, no temporary left
  c.push_back({"disk", "checkpoint on a full disk", [] {
                 const fs::path p = scratch() / "full_disk" / "checkpoint.pt";
                 fs::create_directories(p.parent_path());
                 learner::DqnLearner good(learner::loadLearnerConfig(kTiny));
                 good.saveCheckpoint(p.string(), false);
                 const auto size = fs::file_size(p);
                 try {
                   withFullDisk(4096, [&] { good.saveCheckpoint(p.string(), false); });
                 } catch (const std::exception& e) {
                   if (fs::file_size(p) != size) throw std::logic_error("the last good checkpoint was damaged");
                   for (const auto& f : fs::directory_iterator(p.parent_path()))
                     if (f.path() != p) throw std::logic_error("a temporary file was left: " + f.path().string());
                   learner::DqnLearner(learner::loadLearnerConfig(kTiny)).loadCheckpoint(p.string());  // still loads
                   throw;
                 }
               }, "checkpoint.pt"});
  c.push_back({"disk", "OctoMap save on a full disk", [] {
                 const fs::path p = scratch() / "full_disk_ot" / "world.ot";
                 fs::create_directories(p.parent_path());
                 const sim::World w = sim::loadWorld("compact_living_room", kWorlds);
                 try {
                   withFullDisk(4096, [&] { sim::saveOctree(*w.tree, p.string()); });
                 } catch (const std::exception&) {
                   if (!fs::is_empty(p.parent_path())) throw std::logic_error("a half-written file was left");
                   throw;
                 }
               }, "world.ot"});
  return c;
}

}  // namespace

TEST(BadInput, EveryCaseIsAClearErrorAndNothingIsLost) {
  const std::vector<Case> all = cases();
  size_t ok = 0;
  std::printf("| group | case | error |\n|---|---|---|\n");
  for (const Case& k : all) {
    std::string error;
    bool threw = false;
    try {
      k.run();
    } catch (const std::exception& e) {
      threw = true;
      error = e.what();
    }
    const bool named = threw && error.find(k.expect) != std::string::npos;
    EXPECT_TRUE(threw) << k.group << " / " << k.name << ": accepted without an error";
    EXPECT_TRUE(named) << k.group << " / " << k.name << ": the error does not say '" << k.expect << "': " << error;
    ok += named;
    std::string shown = error.substr(0, 150);
    for (char& ch : shown)
      if (ch == '\n' || ch == '|') ch = ' ';
    std::printf("| %s | %s | %s |\n", k.group.c_str(), k.name.c_str(), shown.c_str());
  }
  std::printf("bad_input: cases=%zu clear_errors=%zu\n", all.size(), ok);
  EXPECT_GE(all.size(), 40u);
  fs::remove_all(scratch());
}

// A depth camera's image read into metres (REP 118): 16UC1 millimetres with 0 = no data (NaN),
// 32FC1 metres as they are, rows taken at their step (a driver may pad them).
TEST(DepthImage, ReadsMillimetresAndMetresRowByRow) {
  sensor_msgs::Image mm = image("16UC1", 3, 2, 2);
  mm.step = 8;  // 6 bytes of pixels, 2 of padding per row
  mm.data.assign(16, 0xff);
  const uint16_t rows[2][3] = {{1234, 0, 20000}, {1, 65535, 500}};
  for (int v = 0; v < 2; ++v) std::memcpy(&mm.data[v * 8], rows[v], 6);
  std::vector<float> m;
  ASSERT_EQ(depthInMetres(mm, m), "");
  ASSERT_EQ(m.size(), 6u);
  EXPECT_FLOAT_EQ(m[0], 1.234f);
  EXPECT_TRUE(std::isnan(m[1])) << m[1];
  EXPECT_FLOAT_EQ(m[2], 20.0f);
  EXPECT_FLOAT_EQ(m[3], 0.001f);
  EXPECT_FLOAT_EQ(m[4], 65.535f);
  EXPECT_FLOAT_EQ(m[5], 0.5f);
  sensor_msgs::Image f = image("32FC1", 2, 2, 4);
  f.step = 12;
  f.data.assign(24, 0);
  const float metres[2][2] = {{1.5f, NAN}, {7.25f, 0.2f}};
  for (int v = 0; v < 2; ++v) std::memcpy(&f.data[v * 12], metres[v], 8);
  ASSERT_EQ(depthInMetres(f, m), "");
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[0], 1.5f);
  EXPECT_TRUE(std::isnan(m[1]));
  EXPECT_EQ(m[2], 7.25f);
  EXPECT_EQ(m[3], 0.2f);
}
