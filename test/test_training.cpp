// Whole training runs, each in its own roslaunch on a free port: a short run with two agents ends
// by itself with a final checkpoint and a closed bag that holds every recorded topic; a resumed run
// continues its counters; experiment.py reproduce trains two seeds at once, flies and reports them on a fresh folder.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <map>
#include <set>

#include <rosbag/bag.h>
#include <rosbag/view.h>

#include "file_text.h"
#include "roslaunch.h"

#include "uav_dqn/Action.h"
#include "uav_dqn/EpisodeStats.h"
#include "uav_dqn/Experience.h"
#include "uav_dqn/TrainStats.h"

namespace fs = std::filesystem;

namespace {

// Runs train.launch to its end on its own master; returns roslaunch's exit status (and its output).
int train(const std::string& args, int timeout_s, std::string* output = nullptr) {
  const LaunchResult r =
      roslaunch("uav_dqn train.launch algorithm:=" + std::string(UAV_DQN_SOURCE_DIR) + "/test/config/tiny.yaml " + args, timeout_s);
  if (output) *output = r.log;
  return r.status;
}

struct BagSummary {
  std::map<std::string, size_t> counts;
  uint64_t first_env_steps = 0, last_updates = 0, last_env_steps = 0;
  uint64_t first_episodes = 0, last_episodes = 0;  // TrainStats: episodes so far
  uint32_t max_policy_version = 0;
  uint64_t min_episode_iteration = UINT64_MAX;
  std::set<std::string> agents_with_episodes;
};

BagSummary readBag(const std::string& path) {
  BagSummary s;
  rosbag::Bag bag(path, rosbag::bagmode::Read);  // throws when not closed and indexed
  bool first = true;
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    ++s.counts[m.getTopic()];
    if (auto t = m.instantiate<uav_dqn::TrainStats>()) {
      if (first) s.first_env_steps = t->env_steps, s.first_episodes = t->episodes, first = false;
      s.last_updates = t->updates, s.last_env_steps = t->env_steps, s.last_episodes = t->episodes;
    }
    if (auto e = m.instantiate<uav_dqn::Experience>()) s.max_policy_version = std::max(s.max_policy_version, e->policy_version);
    if (auto e = m.instantiate<uav_dqn::EpisodeStats>()) {
      s.agents_with_episodes.insert(e->agent);
      s.min_episode_iteration = std::min(s.min_episode_iteration, e->iteration);
    }
  }
  return s;
}

}  // namespace

TEST(TrainingRun, EndsByItselfThenResumes) {
  const fs::path run = fs::temp_directory_path() / ("uav_dqn_run_" + std::to_string(::getpid()));
  fs::remove_all(run);
  // The first run's bag lz4-compressed and split into ~2 MB chunks (train_0_0.bag, train_0_1.bag, ...).
  std::string log;
  // Periodic checkpoints every 50 of its ~200 updates: each written on a thread of its own while
  // the updates go on, each logged once it is on disk, and the final one after the last of them.
  ASSERT_EQ(train("agents:=2 max_iterations:=500 max_episode_steps:=60 bag_split_mb:=2 checkpoint_every_updates:=50 "
                  "run_dir:=" + run.string(), 240, &log),
            0)
      << "the run did not end by itself in time";
  EXPECT_NE(log.find("at 50 updates (periodic; "), std::string::npos) << log;
  EXPECT_NE(log.find("while the updates went on)"), std::string::npos) << log;
  EXPECT_NE(log.find(" updates (final; "), std::string::npos) << log;
  EXPECT_EQ(log.find("checkpoint failed"), std::string::npos) << log;
  // The learner's own sign of a finished training (roslaunch exits 0 when interrupted too), which
  // the experiment tool goes by: RUN/done with its figures, after the final checkpoint.
  EXPECT_NE(fileText(run / "done").find("\niterations: 500\nmax_iterations: 500\nupdates: "), std::string::npos)
      << fileText(run / "done") << log;
  EXPECT_TRUE(fs::exists(run / "checkpoint.pt"));
  EXPECT_TRUE(fs::exists(run / "algorithm.yaml"));
  // How it was trained, for the flights that come after (train.launch's camera, looks and world).
  {
    std::ifstream t(run / "training.yaml");
    const std::string text((std::istreambuf_iterator<char>(t)), {});
    EXPECT_NE(text.find("camera: 'pedra'"), std::string::npos) << text;
    EXPECT_NE(text.find("world: '"), std::string::npos) << text;
  }
  EXPECT_FALSE(fs::exists(run / "train_0.bag"));
  ASSERT_TRUE(fs::exists(run / "train_0_0.bag"));
  ASSERT_TRUE(fs::exists(run / "train_0_1.bag")) << "the bag was not split";
  // The learning curves drawn beside the run while it went, the last time at its end.
  EXPECT_TRUE(fs::exists(run / "learning_curves.png"));
  EXPECT_NE(fileText(run / "learning_curves.csv").find(",uav1,"), std::string::npos) << fileText(run / "learning_curves.csv");
  BagSummary a;
  for (int chunk = 0; fs::exists(run / ("train_0_" + std::to_string(chunk) + ".bag")); ++chunk) {
    EXPECT_FALSE(fs::exists(run / ("train_0_" + std::to_string(chunk) + ".bag.active")));
    const BagSummary c = readBag((run / ("train_0_" + std::to_string(chunk) + ".bag")).string());
    for (const auto& [topic, n] : c.counts) a.counts[topic] += n;
    if (chunk == 0) a.first_env_steps = c.first_env_steps;
    if (c.last_env_steps > 0)
      a.last_updates = c.last_updates, a.last_env_steps = c.last_env_steps, a.last_episodes = c.last_episodes;
    a.max_policy_version = std::max(a.max_policy_version, c.max_policy_version);
    a.agents_with_episodes.insert(c.agents_with_episodes.begin(), c.agents_with_episodes.end());
  }
  {  // lz4 by default, and rosbag info reads the chunk
    std::string info;
    FILE* p = popen(("rosbag info --yaml " + (run / "train_0_0.bag").string() + " 2>&1").c_str(), "r");
    char buf[512];
    while (p && std::fgets(buf, sizeof buf, p)) info += buf;
    if (p) pclose(p);
    EXPECT_NE(info.find("compression: lz4"), std::string::npos) << info;
  }
  for (const std::string topic :
       {"/uav0/action", "/uav0/reward", "/uav0/experience", "/uav0/episode_stats", "/uav0/odom", "/uav0/step_info",
        "/uav1/action", "/uav1/experience", "/uav1/episode_stats", "/tf", "/tf_static", "/learner/train_stats"})
    EXPECT_GT(a.counts[topic], 0u) << topic << " is missing from the bag";
  EXPECT_EQ(a.agents_with_episodes, (std::set<std::string>{"uav0", "uav1"}));  // both agents fed the learner
  EXPECT_GT(a.last_updates, 0u);
  EXPECT_GT(a.max_policy_version, 1u) << "no new policy reached the actors";
  EXPECT_EQ(a.last_env_steps, 500u);

  ASSERT_EQ(train("agents:=1 max_iterations:=800 max_episode_steps:=60 bag_split_mb:=0 resume:=true run_dir:=" +
                  run.string(), 240), 0);
  ASSERT_TRUE(fs::exists(run / "train_1.bag"));
  const BagSummary b = readBag((run / "train_1.bag").string());
  EXPECT_GE(b.first_env_steps, a.last_env_steps) << "the resumed run did not continue the counters";
  EXPECT_GT(a.last_episodes, 0u);
  EXPECT_GE(b.first_episodes, a.last_episodes) << "the resumed run's TrainStats counted its episodes from 0 again";
  ASSERT_NE(b.min_episode_iteration, UINT64_MAX) << "no episode ended in the resumed run";
  EXPECT_GE(b.min_episode_iteration, a.last_env_steps) << "the resumed run's episodes did not continue the run's count";
  EXPECT_GT(b.last_updates, a.last_updates);
  EXPECT_EQ(b.last_env_steps, 800u);
  EXPECT_NE(fileText(run / "done").find("\niterations: 800\nmax_iterations: 800\n"), std::string::npos) << fileText(run / "done");
  // A run that goes on (here to a larger budget) is not done until it says so: a piece stopped
  // before its end leaves no done behind, also where an earlier piece had finished.
  EXPECT_EQ(train("agents:=1 max_iterations:=1000000 max_episode_steps:=60 bag_split_mb:=0 resume:=true run_dir:=" +
                  run.string(), 25),
            124);
  EXPECT_FALSE(fs::exists(run / "done"));
  fs::remove_all(run);
}

// experiment.py reproduce end to end on a fresh folder, as a user starts it: two seeds of a preset trained at
// once (--jobs 2, one learner thread each, a few hundred iterations), flown beside the reference
// policies, reported; called again, it keeps every finished piece (nothing trained or flown twice),
// and a figure deleted by hand is read again from the bags.
// A training with demonstrations (test/config/tiny_dqfd.yaml: half of the exploring episodes the
// gap rule's): the actor says so and flies them with the rule's actions (SOURCE_SCRIPTED in the
// bag, beside its own), and the learner says it trains with them (their marking in the replay
// and the margin loss: test_data_path and test_learner; the progress line: test_replay). With
// another action grid (actions:=wide_yaw): the sim flies it and training.yaml records it.
TEST(TrainingRun, DemonstrationEpisodesReachTheLearner) {
  const fs::path run = fs::temp_directory_path() / ("uav_dqn_dqfd_" + std::to_string(::getpid()));
  fs::remove_all(run);
  const LaunchResult r = roslaunch("uav_dqn train.launch algorithm:=" + std::string(UAV_DQN_SOURCE_DIR) +
                                       "/test/config/tiny_dqfd.yaml actions:=wide_yaw max_iterations:=400 "
                                       "max_episode_steps:=60 run_dir:=" +
                                       run.string(),
                                   240);
  ASSERT_EQ(r.status, 0) << r.log;
  EXPECT_NE(r.log.find("the gap rule on a 80.0 degree field of view, demonstrating 50 % of the episodes"), std::string::npos)
      << r.log;
  EXPECT_NE(r.log.find("learner: demonstrations: the rule flies 50 % of the exploring episodes; margin 0.80, weight 1.00"),
            std::string::npos)
      << r.log;
  EXPECT_NE(r.log.find("sim: action grid 'wide_yaw'"), std::string::npos) << r.log;
  EXPECT_NE(fileText(run / "training.yaml").find("actions: 'wide_yaw'"), std::string::npos) << fileText(run / "training.yaml");
  std::map<uint8_t, size_t> sources;
  rosbag::Bag bag((run / "train_0_0.bag").string(), rosbag::bagmode::Read);
  for (const rosbag::MessageInstance& msg : rosbag::View(bag, rosbag::TopicQuery("/uav0/experience")))
    if (auto e = msg.instantiate<uav_dqn::Experience>(); e && e->action != uav_dqn::Experience::NO_ACTION)
      ++sources[e->action_source];
  EXPECT_GT(sources[uav_dqn::Action::SOURCE_SCRIPTED], 0u);
  EXPECT_GT(sources[uav_dqn::Action::SOURCE_RANDOM] + sources[uav_dqn::Action::SOURCE_GREEDY], 0u);
  fs::remove_all(run);
}

TEST(Reproduce, TrainsTwoSeedsAtOnceFliesAndReportsThemThenKeepsThem) {
  const fs::path d = fs::temp_directory_path() / ("uav_dqn_reproduce_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d / "out");
  // Seed 0 timed before on another machine, in a run that is gone (as a folder copied by --from
  // may hold): a training of seed 0 from zero replaces it, so its time is no part of this report.
  std::ofstream(d / "out/timings.csv") << "phase,world,policy,seed,milliseconds,machine\n"
                                          "train,compact_living_room,tuned,0,123456789,Old CPU / 2 cores / gone\n";
  const std::string cmd = "cd " + d.string() + " && timeout 500 /usr/bin/python3 " + UAV_DQN_SOURCE_DIR +
                          "/scripts/experiment.py reproduce --iterations 300 --seeds '0 1' --jobs 2 --torch-threads 1 "
                          "--worlds compact_living_room --algorithms tuned --flights 1 --distance-cap 5 --unseen-world none --unseen-looks no "
                          "--camera small --out out > log.txt 2>&1";
  auto log = [&] { return fileText(d / "log.txt"); };
  ASSERT_EQ(std::system(cmd.c_str()), 0) << log();
  const fs::path runs = d / "out/runs/compact_living_room/tuned";
  for (const char* seed : {"seed0", "seed1"}) {
    EXPECT_TRUE(fs::exists(runs / seed / "done")) << seed;
    const std::string train_text = fileText(runs / seed / "train_0.log");
    EXPECT_NE(train_text.find("/learner/torch_threads: 1"), std::string::npos) << seed << ": " << train_text;
    for (const fs::path& f : {runs / seed / "flights/flights.csv", runs / seed / "flights/steps.csv",
                              d / "out/metrics/compact_living_room/tuned" / (std::string(seed) + "_metrics.csv")})
      EXPECT_TRUE(fs::exists(f)) << f;
  }
  // Both at once: each learner wrote its algorithm.yaml (at its start) before the other run was done.
  EXPECT_LT(fs::last_write_time(runs / "seed0/algorithm.yaml"), fs::last_write_time(runs / "seed1/done"));
  EXPECT_LT(fs::last_write_time(runs / "seed1/algorithm.yaml"), fs::last_write_time(runs / "seed0/done"));
  for (const char* seed : {"0", "1"})
    EXPECT_TRUE(std::regex_search(
        log(), std::regex(std::string("== train tuned on compact_living_room, seed ") + seed + ", 300 iterations")))
        << log();
  EXPECT_TRUE(fs::exists(d / "out/reference/compact_living_room/reactive/flights.csv"));
  EXPECT_TRUE(fs::exists(d / "out/reference/compact_living_room/starts.csv"));  // world_tool starts, for the report
  const std::string text = fileText(d / "out/report.md");
  EXPECT_NE(text.find("| tuned | 2 |"), std::string::npos) << text;
  EXPECT_NE(text.find("What the starts allow: a policy that never crashes flies "), std::string::npos) << text;
  std::ifstream timings(d / "out/timings.csv");
  std::string header, first;
  std::getline(timings, header), std::getline(timings, first);
  EXPECT_EQ(header, "phase,world,policy,seed,milliseconds,machine");
  EXPECT_TRUE(std::regex_search(first, std::regex("^train,compact_living_room,tuned,[01],[0-9]+,.+ cores / "))) << first;
  EXPECT_EQ(fileText(d / "out/timings.csv").find("Old CPU"), std::string::npos) << fileText(d / "out/timings.csv");
  // The figures: bag_eval's of tuned's lowest seed, in the report.
  const fs::path metrics = d / "out/metrics/compact_living_room/tuned";
  EXPECT_TRUE(fs::exists(metrics / "seed0_distance.png"));
  EXPECT_NE(text.find("![tuned, seed 0: distance](metrics/compact_living_room/tuned/seed0_distance.png)"),
            std::string::npos) << text;
  EXPECT_FALSE(fs::exists(d / "out/plots"));
  const auto metrics_time = fs::last_write_time(metrics / "seed0.txt");

  // Again: nothing is trained, flown or read from the bags twice.
  ASSERT_EQ(std::system(cmd.c_str()), 0) << log();
  EXPECT_EQ(fs::last_write_time(metrics / "seed0.txt"), metrics_time);
  EXPECT_EQ(log().find("== train"), std::string::npos) << log();
  EXPECT_EQ(log().find("== fly"), std::string::npos) << log();
  // A figure deleted by hand is made again (from the bags), the flights are not.
  fs::remove(metrics / "seed0_reward.png");
  ASSERT_EQ(std::system(cmd.c_str()), 0) << log();
  EXPECT_TRUE(fs::exists(metrics / "seed0_reward.png"));
  EXPECT_GT(fs::last_write_time(metrics / "seed0.txt"), metrics_time);
  EXPECT_EQ(log().find("== fly"), std::string::npos) << log();
  fs::remove_all(d);
}
