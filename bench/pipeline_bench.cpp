// Pipeline benchmark: iterations per second of the whole training pipeline (sim + reward + actor +
// learner over ROS, one agent, a preset: improved by default), the share of each step spent in ROS
// transport, and the learner's share (the pipeline's updates/s over the learner's own, measured in
// the same run at the same threads and precision). The transport share compares the random phase
// (before wait_before_train, no updates) of the pipeline with the same work in one process without
// ROS: render (the same camera and randomised looks), reward, the actor's core (ActorCore, as in the
// node), replay. The learner's share compares like with like: the pipeline and the learner alone
// run the preset scaled to a target copy every 100 updates (learner_rate.h), so that the bench's few
// hundred updates cover several copies and the target-feature cache reuses what it does in the
// steady state of a training (the preset itself would stay inside its first 2000-update period).
// Usage: rosrun uav_dqn pipeline_bench [training_iterations] [learner_torch_threads] [algorithm]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <stdexcept>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "common/atomic_file.h"
#include "common/free_port.h"

#include "args.h"
#include "learner_rate.h"
#include "actor/actor_core.h"
#include "evaluation/metrics.h"
#include "learner/dqn.h"
#include "reward/reward.h"
#include "sim/simulator.h"
#include "uav_dqn/TrainStats.h"

namespace fs = std::filesystem;
using namespace uav_dqn;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// The sim as train.launch runs it by default: the paper's camera (config/camera/pedra.yaml: 320 x
// 180) and a look drawn per episode (config/appearance/randomized.yaml).
sim::SimConfig trainingSim() {
  sim::SimConfig c;
  c.camera.width = 320, c.camera.height = 180;
  c.randomization = sim::loadAppearanceRanges(std::string(UAV_DQN_SOURCE_DIR) + "/config/appearance/randomized.yaml");
  return c;
}

// The actor's and the learner's per-step work of the random phase, in one process: the same
// ActorCore as the actor node, the same replay as the learner.
double inProcessStepsPerSecond(const learner::LearnerConfig& cfg, int steps) {
  sim::Simulator sim(sim::loadWorld("long_corridor", std::string(UAV_DQN_SOURCE_DIR) + "/config/worlds"),
                     trainingSim());
  reward::DepthReward reward(reward::RewardConfig{});
  actor::ActorConfig ac;
  ac.seed = 1;
  actor::ActorCore core(cfg, ac);
  learner::ReplayBuffer replay(learner::replayLayout(cfg), cfg.network.input_size * cfg.network.input_size * 3,
                               cfg.network.recurrent ? cfg.network.lstm_units : 0);
  const sim::CameraModel& cam = sim.config().camera;
  std::vector<float> depth(cam.width * cam.height);
  std::vector<uint8_t> rgb(cam.width * cam.height * 3);
  sim.reset(-1);
  core.startEpisode();
  const double t0 = now();
  for (int i = 0; i < steps; ++i) {
    sim.render(depth.data(), rgb.data());
    const reward::RewardResult r = reward.compute(depth.data(), cam.width, cam.height, cam.width);
    actor::Observation o;
    o.episode = sim.state().episode, o.step = sim.state().step;
    o.rgb = rgb.data(), o.rgb_bytes = rgb.size(), o.width = cam.width, o.height = cam.height, o.row_bytes = cam.width * 3;
    o.reward = r.reward, o.crash = r.crash, o.collision = sim.state().collision, o.position = sim.state().position;
    o.wall_time_s = now();
    const actor::Decision d = core.step(o);
    if (d.kind == actor::Decision::Kind::kIgnore) throw std::logic_error("pipeline_bench: an episode was not started");
    learner::ObservationRecord rec;
    rec.episode = o.episode, rec.step = o.step, rec.pixels = d.frame->data(), rec.reward = d.reward;
    rec.terminal = d.terminal, rec.truncated = d.truncated, rec.action = d.action;
    if (!d.h.empty()) rec.h = d.h.data(), rec.c = d.c.data();
    replay.add(rec);
    if (d.kind == actor::Decision::Kind::kEnd) sim.reset(-1), core.startEpisode();
    else sim.step(d.action);
  }
  return steps / (now() - t0);
}

}  // namespace

int main(int argc, char** argv) {
  const char* usage = "pipeline_bench [training_iterations] [threads] [algorithm: improved | traditional | tuned]";
  const int training = static_cast<int>(uav_dqn::bench::positiveArg(argc, argv, 1, 300, usage));
  const int threads = static_cast<int>(uav_dqn::bench::positiveArg(argc, argv, 2, 2, usage));
  const std::string algorithm = argc > 3 ? argv[3] : "improved";
  const std::string dir = UAV_DQN_SOURCE_DIR;
  const std::string algorithm_file = dir + "/config/algorithms/" + algorithm + ".yaml";
  if (!fs::exists(algorithm_file)) {
    std::fprintf(stderr, "usage: %s\n  no algorithm '%s'\n", usage, algorithm.c_str());
    return 2;
  }
  learner::LearnerConfig cfg = uav_dqn::bench::steadyStateConfig(learner::loadLearnerConfig(algorithm_file));
  cfg.torch_threads = threads, cfg.seed = 0;  // as train.launch's arguments below set them
  const double own_ups = uav_dqn::bench::steadyUpdatesPerSecond(cfg, 5.0);  // no ROS, no actors
  std::printf("the learner alone (%s, %d thread(s), %s, target copy every %d updates, replay %d): %.2f updates/s\n",
              algorithm.c_str(), threads, learner::precisionName(learner::resolvePrecision(cfg.network.precision)),
              cfg.update.target_update_interval, cfg.replay.capacity, own_ups);
  const double inproc = inProcessStepsPerSecond(cfg, 3000);
  std::printf("in one process (render + reward + policy + replay): %.1f steps/s\n", inproc);

  const fs::path run = fs::temp_directory_path() / ("uav_dqn_pipeline_bench_" + std::to_string(::getpid()));
  const std::string scaled_file = run.string() + "_algorithm.yaml";  // the configuration measured alone
  const std::string log = run.string() + ".log";  // roslaunch's output: kept only when something failed
  try {
    writeFileAtomically(scaled_file, learner::toYaml(cfg));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pipeline_bench: %s\n", e.what());
    return 1;
  }
  const int port = uav_dqn::freePort();
  const int64_t max_it = cfg.exploration.wait_before_train + training;
  const std::string cmd = "ROS_MASTER_URI=http://localhost:" + std::to_string(port) + " roslaunch -p " +
                          std::to_string(port) + " uav_dqn train.launch algorithm:=" + scaled_file +
                          " torch_threads:=" + std::to_string(threads) +
                          " max_iterations:=" + std::to_string(max_it) +
                          " run_dir:=" + run.string() + " > " + log + " 2>&1";
  std::printf("running the pipeline for %ld iterations (%ld random, %d training): %s\n", static_cast<long>(max_it),
              static_cast<long>(cfg.exploration.wait_before_train), training, cmd.c_str());
  std::fflush(stdout);
  const int rc = std::system(cmd.c_str());
  fs::remove(scaled_file);
  if (rc != 0) {
    std::fprintf(stderr, "pipeline_bench: the pipeline failed, see %s\n", log.c_str());
    return 1;
  }
  // The run's own copy of its configuration: the pipeline ran the configuration measured alone.
  if (learner::toYaml(learner::loadLearnerConfig((run / "algorithm.yaml").string())) != learner::toYaml(cfg)) {
    std::fprintf(stderr, "pipeline_bench: the pipeline ran another configuration than the one measured alone (see %s)\n",
                 (run / "algorithm.yaml").string().c_str());
    return 1;
  }
  double random_sum = 0, train_sum = 0, upd_sum = 0;
  int random_n = 0, train_n = 0;
  std::vector<uav_dqn::TrainStats> reports;
  try {
    for (const std::string& chunk : uav_dqn::evaluation::runBags(run.string())) {
      rosbag::Bag bag(chunk, rosbag::bagmode::Read);
      for (const auto& m : rosbag::View(bag, rosbag::TopicQuery("/learner/train_stats")))
        if (auto s = m.instantiate<uav_dqn::TrainStats>()) reports.push_back(*s);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pipeline_bench: cannot read the run's bag: %s (see %s)\n", e.what(), log.c_str());
    return 1;
  }
  // Skip the first and last reports (start-up, end) of each phase.
  for (size_t i = 1; i + 1 < reports.size(); ++i) {
    const auto& s = reports[i];
    if (s.updates == 0 && reports[i + 1].updates == 0) random_sum += s.env_steps_per_s, ++random_n;
    if (reports[i - 1].updates > 0) train_sum += s.env_steps_per_s, upd_sum += s.updates_per_s, ++train_n;
  }
  const double random_rate = random_n ? random_sum / random_n : 0, train_rate = train_n ? train_sum / train_n : 0;
  const double share = random_rate > 0 ? std::max(0.0, 1.0 - random_rate / inproc) : 0.0;
  const double pipeline_ups = train_n ? upd_sum / train_n : 0.0;
  std::printf("pipeline random phase: %.1f steps/s; training phase: %.2f iterations/s at %.2f updates/s\n",
              random_rate, train_rate, pipeline_ups);
  // learner_share: the pipeline's updates/s over the learner's own (1: ROS and the actors cost nothing).
  std::printf("pipeline_bench: iterations_per_s=%.2f transport_share=%.2f learner_share=%.2f\n", train_rate, share,
              own_ups > 0 ? pipeline_ups / own_ups : 0.0);
  fs::remove_all(run);
  fs::remove(log);
  return 0;
}
