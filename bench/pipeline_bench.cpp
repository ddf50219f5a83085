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
// With a set of worlds as its fourth argument it runs the same training over the set too and prints
// world_set_ratio: its training-phase iterations/s over the one world's (config/sim.yaml's blocks
// of episodes, the next world built in the background; the goal is >= 0.95).
// Usage: rosrun uav_dqn pipeline_bench [training_iterations] [learner_torch_threads] [algorithm] [world set]
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <optional>
#include <stdexcept>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "common/atomic_file.h"
#include "common/free_port.h"

#include "args.h"
#include "in_process.h"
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

struct Rates {
  double random = 0, training = 0, updates = 0;  // steps/s before training, iterations/s and updates/s after
};

// train.launch for wait_before_train + `training` iterations in `world` (a world or a set), its
// rates read from the run's TrainStats (the first and last report of each phase left out).
std::optional<Rates> runPipeline(const learner::LearnerConfig& cfg, int training, int threads, const std::string& world,
                                 const std::string& tag) {
  const fs::path run = fs::temp_directory_path() / ("uav_dqn_pipeline_bench_" + std::to_string(::getpid()) + "_" + tag);
  const std::string scaled_file = run.string() + "_algorithm.yaml";  // the configuration measured alone
  const std::string log = run.string() + ".log";  // roslaunch's output: kept only when something failed
  try {
    writeFileAtomically(scaled_file, learner::toYaml(cfg));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "pipeline_bench: %s\n", e.what());
    return std::nullopt;
  }
  const int port = uav_dqn::freePort();
  const int64_t max_it = cfg.exploration.wait_before_train + training;
  const std::string cmd = "ROS_MASTER_URI=http://localhost:" + std::to_string(port) + " roslaunch -p " +
                          std::to_string(port) + " uav_dqn train.launch algorithm:=" + scaled_file +
                          " torch_threads:=" + std::to_string(threads) +
                          " max_iterations:=" + std::to_string(max_it) +
                          " run_dir:=" + run.string() + " world:='" + world + "' > " + log + " 2>&1";
  std::printf("running the pipeline for %ld iterations (%ld random, %d training): %s\n", static_cast<long>(max_it),
              static_cast<long>(cfg.exploration.wait_before_train), training, cmd.c_str());
  std::fflush(stdout);
  const int rc = std::system(cmd.c_str());
  fs::remove(scaled_file);
  if (rc != 0) {
    std::fprintf(stderr, "pipeline_bench: the pipeline failed, see %s\n", log.c_str());
    return std::nullopt;
  }
  // The run's own copy of its configuration: the pipeline ran the configuration measured alone.
  if (learner::toYaml(learner::loadLearnerConfig((run / "algorithm.yaml").string())) != learner::toYaml(cfg)) {
    std::fprintf(stderr, "pipeline_bench: the pipeline ran another configuration than the one measured alone (see %s)\n",
                 (run / "algorithm.yaml").string().c_str());
    return std::nullopt;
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
    return std::nullopt;
  }
  // Skip the first and last reports (start-up, end) of each phase.
  for (size_t i = 1; i + 1 < reports.size(); ++i) {
    const auto& s = reports[i];
    if (s.updates == 0 && reports[i + 1].updates == 0) random_sum += s.env_steps_per_s, ++random_n;
    if (reports[i - 1].updates > 0) train_sum += s.env_steps_per_s, upd_sum += s.updates_per_s, ++train_n;
  }
  Rates r;
  r.random = random_n ? random_sum / random_n : 0, r.training = train_n ? train_sum / train_n : 0;
  r.updates = train_n ? upd_sum / train_n : 0.0;
  std::printf("pipeline in %s: random phase %.1f steps/s; training phase %.2f iterations/s at %.2f updates/s\n",
              world.c_str(), r.random, r.training, r.updates);
  fs::remove_all(run);
  fs::remove(log);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  const char* usage = "pipeline_bench [training_iterations] [threads] [algorithm: improved | traditional | tuned] [world set]";
  const int training = static_cast<int>(uav_dqn::bench::positiveArg(argc, argv, 1, 300, usage));
  const int threads = static_cast<int>(uav_dqn::bench::positiveArg(argc, argv, 2, 2, usage));
  const std::string algorithm = argc > 3 ? argv[3] : "improved";
  const std::string worlds = argc > 4 ? argv[4] : "";  // a set of worlds to compare with long_corridor alone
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
  sim::Simulator sim(sim::loadWorld("long_corridor", dir + "/config/worlds"), uav_dqn::bench::trainingSim());
  const double inproc = uav_dqn::bench::inProcessStepsPerSecond(sim, cfg, 3000);
  std::printf("in one process (render + reward + policy + replay): %.1f steps/s\n", inproc);

  const std::optional<Rates> one = runPipeline(cfg, training, threads, "long_corridor", "one");
  if (!one) return 1;
  const double share = one->random > 0 ? std::max(0.0, 1.0 - one->random / inproc) : 0.0;
  // learner_share: the pipeline's updates/s over the learner's own (1: ROS and the actors cost nothing).
  std::printf("pipeline_bench: iterations_per_s=%.2f transport_share=%.2f learner_share=%.2f\n", one->training, share,
              own_ups > 0 ? one->updates / own_ups : 0.0);
  if (worlds.empty()) return 0;
  // The same training over a set of worlds (config/sim.yaml's blocks): what switching costs.
  const std::optional<Rates> set = runPipeline(cfg, training, threads, worlds, "set");
  if (!set) return 1;
  std::printf("pipeline_bench: world_set_ratio=%.3f random_phase_ratio=%.3f (over the set against long_corridor alone)\n",
              one->training > 0 ? set->training / one->training : 0.0, one->random > 0 ? set->random / one->random : 0.0);
  return 0;
}
