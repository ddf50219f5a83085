// The learner node: Experience from any number of agents in, transitions rebuilt per agent, Double
// DQN updates on a thread of their own at the configured replay ratio (wait_before_train,
// train_interval), PolicyWeights (latched) every K updates, TrainStats every few seconds,
// checkpoints every M updates (written to disk beside the updates), on the save_checkpoint service
// and on shutdown; resume from the newest checkpoint. A run that reached max_iterations ends with
// RUN/done (its figures, written after the final checkpoint): the experiment tool's sign of a
// finished training.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include "learner/checkpoint_file.h"
#include "learner/dqn.h"
#include "uav_dqn/EpisodeStats.h"
#include "uav_dqn/Experience.h"
#include "uav_dqn/PolicyWeights.h"

namespace uav_dqn {

class LearnerRos {
 public:
  LearnerRos(ros::NodeHandle nh, ros::NodeHandle pnh);  // throws on bad configuration or checkpoint
  ~LearnerRos();                                        // stops the thread; final checkpoint
  bool done() const { return done_; }                   // max_iterations reached
  const std::string& runDir() const { return run_dir_; }

  // What is wrong with an Experience for this learner, or an empty string.
  static std::string checkExperience(const Experience& e, const learner::NetworkConfig& net);
  // An Experience as the replay's observation of agent `agent` (its pointers point into msg).
  static learner::ObservationRecord recordOf(int agent, const Experience& msg);
  // The learner's greedy network as the PolicyWeights message of version `version` (stamped now).
  static PolicyWeights weightsMessage(const learner::DqnLearner& learner, uint32_t version);

 private:
  struct Agent {
    std::string name;
    int id = 0;
    ros::Subscriber experience_sub, stats_sub;
    uint32_t last_episode = 0, last_step = 0;
    bool seen = false;
    uint64_t gaps = 0;
  };

  void onExperience(int agent, const Experience::ConstPtr& msg);
  void onEpisodeStats(const EpisodeStats::ConstPtr& msg);
  bool onSave(std_srvs::Trigger::Request& req, std_srvs::Trigger::Response& res);
  void trainLoop();
  void intake(int agent, const Experience& msg);  // one Experience into the replay (training thread)
  int64_t updatesDue() const;  // updates the replay ratio asks for, given the steps received
  bool updateDue() const { return learner_->ready() && learner_->updates() < updatesDue(); }
  void publishWeights();
  void publishStats(double dt);
  void progress(double dt);
  // false when it failed (logged). in_background (the periodic one): serialised here, which the
  // updates wait for, and written to disk on a thread of its own while they go on; otherwise
  // written before it returns. Either way after the write in flight, if any: one at a time.
  bool checkpoint(const char* why, bool in_background = false);
  void finishWrite(bool wait);  // the background write's outcome logged once it is done (or, wait: now)
  void reportSave(bool ok, const std::string& message);  // save_message_ and the log
  void markDone();                    // RUN/done, after the final checkpoint

  ros::NodeHandle nh_;
  std::unique_ptr<learner::DqnLearner> learner_;
  std::string run_dir_, checkpoint_path_;
  int64_t max_iterations_ = 0;
  int weights_every_ = 50, checkpoint_every_ = 1000;
  double stats_period_s_ = 0.5, progress_period_s_ = 5.0;
  bool save_replay_ = true;

  std::vector<std::unique_ptr<Agent>> agents_;
  ros::Publisher weights_pub_, stats_pub_;
  ros::ServiceServer save_srv_;

  std::mutex mutex_;  // guards queue_, episodes_, save requests
  std::condition_variable wake_;
  std::deque<std::pair<int, Experience::ConstPtr>> queue_;
  std::deque<EpisodeStats> episodes_;  // recent, for the progress line
  bool save_requested_ = false, save_done_ = false;
  std::string save_message_;
  std::condition_variable saved_;

  learner::CheckpointWriter writer_;  // training thread only
  std::string write_message_;         // what is logged when the background write succeeds

  std::atomic<bool> stop_{false}, done_{false};
  std::thread thread_;
  uint32_t version_ = 0;

  // Accumulated between reports (training thread only).
  double loss_sum_ = 0, q_sum_ = 0, q_max_ = -1e30, td_sum_ = 0, feature_std_sum_ = 0;
  int n_stats_ = 0;
  double progress_loss_sum_ = 0;  // between progress lines
  int progress_n_ = 0;
  int64_t progress_target_frames_ = 0, progress_target_computed_ = 0;  // target frames seen, computed
  double progress_demonstration_share_sum_ = 0, progress_margin_loss_sum_ = 0;  // demonstrations: share, margin loss
  int64_t updates_at_report_ = 0, env_at_report_ = 0, updates_at_progress_ = 0, env_at_progress_ = 0;
};

}  // namespace uav_dqn
