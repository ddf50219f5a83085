// Pipeline benchmark: iterations per second of the whole training pipeline (sim + reward + actor +
// learner over ROS, one agent, the default improved configuration) and the share of each step spent
// in ROS transport. The share compares the random phase (before wait_before_train, no updates) of
// the pipeline with the same work in one process without ROS: render, reward, policy, replay.
// Usage: rosrun uav_dqn pipeline_bench [training_iterations] [learner_torch_threads]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "common/free_port.h"

#include "args.h"
#include "learner/dqn.h"
#include "reward/reward.h"
#include "sim/simulator.h"
#include "uav_dqn/TrainStats.h"

namespace fs = std::filesystem;
using namespace uav_dqn;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// The actor's and the learner's per-step work of the random phase, in one process.
double inProcessStepsPerSecond(const learner::LearnerConfig& cfg, int steps) {
  sim::Simulator sim(sim::loadWorld("long_corridor", std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds"),
                     sim::SimConfig{});
  reward::DepthReward reward(reward::RewardConfig{});
  learner::Policy policy(cfg.network, 1);
  learner::ReplayBuffer replay(cfg.replay, cfg.network.input_size * cfg.network.input_size * 3, cfg.network.lstm_units);
  const sim::CameraModel& cam = sim.config().camera;
  std::vector<float> depth(cam.width * cam.height);
  std::vector<uint8_t> rgb(cam.width * cam.height * 3);
  learner::RecurrentState state;
  std::vector<float> h(cfg.network.lstm_units, 0.0f);
  sim.reset(-1);
  const double t0 = now();
  for (int i = 0; i < steps; ++i) {
    sim.render(depth.data(), rgb.data());
    const reward::RewardResult r = reward.compute(depth.data(), cam.width, cam.height, cam.width);
    const learner::ActResult a = policy.act(rgb.data(), state, 0.0, false);
    learner::ObservationRecord o;
    o.episode = sim.state().episode, o.step = sim.state().step, o.pixels = rgb.data(), o.reward = r.reward;
    o.action = a.action, o.h = h.data(), o.c = h.data();
    replay.add(o);
    if (r.crash || sim.step(a.action).collision) sim.reset(-1), state = {};
  }
  return steps / (now() - t0);
}

}  // namespace

int main(int argc, char** argv) {
  const char* usage = "pipeline_bench [training_iterations] [threads]";
  const int training = static_cast<int>(uav_dqn::bench::positiveArg(argc, argv, 1, 300, usage));
  const int threads = static_cast<int>(uav_dqn::bench::positiveArg(argc, argv, 2, 2, usage));
  const std::string dir = UAV_DQN_SOURCE_DIR;
  const learner::LearnerConfig cfg = learner::loadLearnerConfig(dir + "/config/algorithms/improved.yaml");
  const double inproc = inProcessStepsPerSecond(cfg, 3000);
  std::printf("in one process (render + reward + policy + replay): %.1f steps/s\n", inproc);

  const fs::path run = fs::temp_directory_path() / ("uav_dqn_pipeline_bench_" + std::to_string(::getpid()));
  const int port = uav_dqn::freePort();
  const int64_t max_it = cfg.exploration.wait_before_train + training;
  const std::string cmd = "ROS_MASTER_URI=http://localhost:" + std::to_string(port) + " roslaunch -p " +
                          std::to_string(port) + " uav_dqn train.launch torch_threads:=" + std::to_string(threads) +
                          " max_iterations:=" + std::to_string(max_it) +
                          " run_dir:=" + run.string() + " > " + run.string() + ".log 2>&1";
  std::printf("running the pipeline for %ld iterations (%ld random, %d training): %s\n", static_cast<long>(max_it),
              static_cast<long>(cfg.exploration.wait_before_train), training, cmd.c_str());
  std::fflush(stdout);
  if (std::system(cmd.c_str()) != 0) {
    std::fprintf(stderr, "pipeline_bench: the pipeline failed, see %s.log\n", run.string().c_str());
    return 1;
  }
  double random_sum = 0, train_sum = 0, upd_sum = 0;
  int random_n = 0, train_n = 0;
  rosbag::Bag bag((run / "train_0.bag").string(), rosbag::bagmode::Read);
  std::vector<uav_dqn::TrainStats> reports;
  for (const auto& m : rosbag::View(bag, rosbag::TopicQuery("/learner/train_stats")))
    if (auto s = m.instantiate<uav_dqn::TrainStats>()) reports.push_back(*s);
  // Skip the first and last reports (start-up, end) of each phase.
  for (size_t i = 1; i + 1 < reports.size(); ++i) {
    const auto& s = reports[i];
    if (s.updates == 0 && reports[i + 1].updates == 0) random_sum += s.env_steps_per_s, ++random_n;
    if (reports[i - 1].updates > 0) train_sum += s.env_steps_per_s, upd_sum += s.updates_per_s, ++train_n;
  }
  const double random_rate = random_n ? random_sum / random_n : 0, train_rate = train_n ? train_sum / train_n : 0;
  const double share = random_rate > 0 ? std::max(0.0, 1.0 - random_rate / inproc) : 0.0;
  std::printf("pipeline random phase: %.1f steps/s; training phase: %.2f iterations/s at %.2f updates/s\n",
              random_rate, train_rate, train_n ? upd_sum / train_n : 0.0);
  std::printf("pipeline_bench: iterations_per_s=%.2f transport_share=%.2f\n", train_rate, share);
  fs::remove_all(run);
  return 0;
}
