// The actor node: joins the RGB image, the StepReward and the odometry of each step exactly, runs
// the policy (with its recurrent state, reset at every episode start), chooses the action by the
// configured exploration, publishes Action and Experience, ends episodes (crash, collision, time
// limit, distance cap) with EpisodeStats and a reset. Takes new weights from the learner whenever
// they arrive and keeps acting on the last ones when the learner is gone.
// ~policy selects what acts: "network" (the Q-network), or a reference policy of the validation:
// "random" (uniform actions), "reactive" (the deepest cell of the depth image) or "gap" (the widest
// free gap with a clearance margin; both in
// actor/reference_policy.h; they also join camera/depth/image_raw and read the sim's action grid).
#pragma once

#include <memory>
#include <random>
#include <string>

#include <message_filters/pass_through.h>
#include <message_filters/subscriber.h>
#include <message_filters/time_synchronizer.h>
#include <nav_msgs/Odometry.h>
#include <ros/ros.h>
#include <sensor_msgs/Image.h>

#include "actor/actor_core.h"
#include "actor/reference_policy.h"
#include "evaluation/listeners.h"
#include "learner/policy.h"
#include "uav_dqn/Experience.h"
#include "uav_dqn/PolicyWeights.h"
#include "uav_dqn/StepInfo.h"
#include "uav_dqn/StepReward.h"
#include "uav_dqn/TrainStats.h"

namespace uav_dqn {

class ActorRos {
 public:
  ActorRos(ros::NodeHandle nh, ros::NodeHandle pnh);  // throws ParamError / ConfigError / CheckpointError
  bool start();                                       // waits for the sim's reset service, starts episode 1

  // The Experience message of a decision (kAct or kEnd with has_experience) for this step.
  static Experience experienceOf(const actor::Decision& d, const StepReward& r, const sensor_msgs::Image& image,
                                 const std::string& agent, const learner::NetworkConfig& net, uint32_t policy_version);

  // Where a decision's action came from (Action::SOURCE_*): the rule's for a reference policy and in
  // a demonstration episode (the learner marks those transitions), else greedy or random.
  static uint8_t actionSource(actor::PolicyKind kind, const actor::Decision& d);

  // What is wrong with an image for the policy, or an empty string.
  static std::string checkImage(const sensor_msgs::Image& image, int expected_width, int expected_height);

 private:
  using PolicyKind = actor::PolicyKind;  // kReference: the reactive or the gap rule
  using Sync = message_filters::TimeSynchronizer<sensor_msgs::Image, StepReward, nav_msgs::Odometry>;
  using SyncDepth =
      message_filters::TimeSynchronizer<sensor_msgs::Image, StepReward, nav_msgs::Odometry, sensor_msgs::Image>;
  void onImage(const sensor_msgs::Image::ConstPtr& image);
  void onStep(const sensor_msgs::Image::ConstPtr& image, const StepReward::ConstPtr& reward,
              const nav_msgs::Odometry::ConstPtr& odom, const sensor_msgs::Image::ConstPtr& depth);
  void onStepWithoutDepth(const sensor_msgs::Image::ConstPtr& image, const StepReward::ConstPtr& reward,
                          const nav_msgs::Odometry::ConstPtr& odom);
  // A depth image (32FC1 metres or 16UC1 millimetres, common/depth_image.h) in metres, as a view
  // of depth_m_; throws std::invalid_argument naming what is wrong.
  actor::ImageView depthView(const sensor_msgs::Image& depth);
  // The reference rule's (reactive or gap) action for this step's depth view (from depthView).
  int referenceAction(const actor::ImageView& depth) const;
  void process();
  void onWeights(const PolicyWeights::ConstPtr& msg);
  void subscribeWeights(const std::string& topic);  // a new subscription: the latched weights come again
  void onTrainStats(const TrainStats::ConstPtr& msg);
  void onStepInfo(const StepInfo::ConstPtr& info);
  void onTimer();
  bool reset();
  bool throttled() const;

  ros::NodeHandle nh_;
  std::string agent_;
  learner::LearnerConfig algorithm_;
  PolicyKind kind_ = PolicyKind::kNetwork;
  std::unique_ptr<actor::ActorCore> core_;  // the policy, the schedule and the episode's bookkeeping
  std::vector<double> climb_deg_, yaw_deg_;  // the sim's action grid (kReactive)
  float reactive_max_depth_m_ = 10.0f;
  bool uses_rule_ = false;  // a reference rule flies (kReference, or a network's demonstrations)
  bool gap_rule_ = false;   // the gap rule (policy:=gap, demonstrations), else the reactive one
  bool needs_depth_ = false;  // the depth image joins each step (a reference rule, a network seeing depth)
  actor::GapConfig gap_;
  actor::EpisodeLimits limits_;
  bool greedy_ = false, publish_experience_ = true, sync_with_learner_ = true;
  int start_index_ = -1, expected_width_ = 0, expected_height_ = 0, max_lead_ = 200;
  int max_episodes_ = 0;  // 0: no limit (evaluation flights stop after this many)
  bool drawn_starts_ = true;    // episode i starts at the sim's draw i (see the constructor)
  bool exit_when_done_ = true, done_ = false;  // after max_episodes: exit, or stay idle (evaluate.launch)
  // Before the first episode: an evaluation's recorder and report (evaluation/listeners.h).
  evaluation::Listeners listeners_;
  int64_t max_iterations_ = 0;  // the run's length: stop acting once the learner has received it

  uint32_t policy_version_ = 0;   // 0: this actor's own initial weights
  bool have_stats_ = false, learner_gone_ = false;
  bool weights_from_learner_ = false;  // policy weights arrived (a checkpoint's are not the learner's)
  ros::WallTime weights_publisher_since_;  // waiting for the first weights: since when a learner publishes them
  TrainStats last_stats_;
  uint64_t iteration_at_stats_ = 0;

  // The step that waits for the learner (lock-step with the replay ratio).
  sensor_msgs::Image::ConstPtr pending_image_;
  StepReward::ConstPtr pending_reward_;
  nav_msgs::Odometry::ConstPtr pending_odom_;
  sensor_msgs::Image::ConstPtr pending_depth_;
  ros::WallTime last_progress_;

  ros::Publisher action_pub_, experience_pub_, stats_pub_;
  ros::Subscriber weights_sub_, train_stats_sub_, step_info_sub_;
  std::string last_refusal_;  // the sim's last StepInfo message for an action that did not step
  ros::ServiceClient reset_;
  ros::WallTimer timer_;
  message_filters::Subscriber<sensor_msgs::Image> image_sub_;
  message_filters::PassThrough<sensor_msgs::Image> valid_images_;
  message_filters::Subscriber<StepReward> reward_sub_;
  message_filters::Subscriber<nav_msgs::Odometry> odom_sub_;
  message_filters::Subscriber<sensor_msgs::Image> depth_sub_;
  std::vector<float> depth_m_;  // this step's depth image in metres (depthView)
  std::unique_ptr<Sync> sync_;
  std::unique_ptr<SyncDepth> sync_depth_;
};

}  // namespace uav_dqn
