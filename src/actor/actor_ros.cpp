#include "actor/actor_ros.h"

#include <ros/package.h>
#include <sensor_msgs/image_encodings.h>

#include "actor/reference_policy.h"
#include "common/params.h"
#include "common/process.h"
#include "uav_dqn/Action.h"
#include "uav_dqn/EpisodeStats.h"
#include "uav_dqn/Experience.h"
#include "uav_dqn/ResetEpisode.h"

namespace uav_dqn {

ActorRos::ActorRos(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh) {
  const Params p(pnh);
  std::string ns = nh.getNamespace();
  while (!ns.empty() && ns.front() == '/') ns.erase(ns.begin());
  agent_ = p.text("agent", ns.empty() ? "agent" : ns);
  algorithm_ = learner::loadLearnerConfig(
      p.text("algorithm", ros::package::getPath("uav_dqn") + "/config/algorithms/improved.yaml"));
  limits_.max_steps = p.integer("max_episode_steps", 1000, 1, 100'000'000);
  limits_.distance_cap_m = p.number("distance_cap_m", 0.0, 0.0, 1e7);
  const std::string kind = p.text("policy", "network");
  if (kind == "random") kind_ = PolicyKind::kRandom;
  else if (kind == "reactive") kind_ = PolicyKind::kReactive;
  else if (kind != "network")
    throw ParamError("parameter " + p.fullName("policy") + " is '" + kind + "'; use network, random or reactive");
  // A reference policy is a fixed rule: greedy, no exploration schedule, no learner.
  greedy_ = kind_ != PolicyKind::kNetwork || p.flag("greedy", false);
  publish_experience_ = p.flag("publish_experience", !greedy_);
  sync_with_learner_ = kind_ == PolicyKind::kNetwork && p.flag("sync_with_learner", !greedy_);
  max_lead_ = p.integer("max_lead_iterations", 200, 1, 100'000'000);
  max_episodes_ = p.integer("max_episodes", 0, 0, 100'000'000);
  exit_when_done_ = p.flag("exit_when_done", true);
  wait_for_recorder_ = p.flag("wait_for_recorder", false);
  episode_stats_listeners_ = p.integer("episode_stats_listeners", 0, 0, 1000);
  max_iterations_ = static_cast<int64_t>(p.number("max_iterations", 0, 0, 1e12));
  start_index_ = p.integer("start_index", ResetEpisode::Request::RANDOM_START, -1, 1 << 20);
  expected_width_ = p.integer("image_width_px", 0, 0, 8192);
  expected_height_ = p.integer("image_height_px", 0, 0, 8192);
  const int seed = p.integer("seed", 0, 0, std::numeric_limits<int>::max());
  rng_.seed(static_cast<uint64_t>(seed) * 104729 + 3);
  const std::string checkpoint = p.text("checkpoint", "");
  if (kind_ == PolicyKind::kNetwork && checkpoint.empty() && p.flag("require_checkpoint", false))
    throw ParamError("parameter " + p.fullName("checkpoint") + " is empty: give a trained policy (checkpoint:=RUN/"
                     "checkpoint.pt), or fly a reference policy (policy:=random or policy:=reactive)");
  if (kind_ != PolicyKind::kNetwork) {
    if (!checkpoint.empty())
      throw ParamError("parameter " + p.fullName("checkpoint") + " is set but the " + kind + " policy uses no network");
    const Params sim(ros::NodeHandle(nh, "sim"));
    climb_deg_ = sim.numbers("actions/climb_angles_deg", {});
    yaw_deg_ = sim.numbers("actions/yaw_angles_deg", {});
    if (climb_deg_.size() * yaw_deg_.size() != static_cast<size_t>(algorithm_.network.num_actions))
      throw ParamError("the sim's action grid (" + sim.fullName("actions/climb_angles_deg") + " x " +
                       sim.fullName("actions/yaw_angles_deg") + ": " + std::to_string(climb_deg_.size()) + " x " +
                       std::to_string(yaw_deg_.size()) + ") does not give the algorithm's " +
                       std::to_string(algorithm_.network.num_actions) + " actions");
    reactive_max_depth_m_ = static_cast<float>(p.number("reactive_max_depth_m", 10.0, 0.1, 1000.0));
  }
  learner::tuneProcess(1);

  if (kind_ == PolicyKind::kNetwork)
    policy_ = std::make_unique<learner::Policy>(algorithm_.network, static_cast<uint64_t>(seed) * 7919 + 17);
  if (!checkpoint.empty()) {
    policy_->loadCheckpointWeights(checkpoint);
    have_weights_ = true;
    ROS_INFO("actor %s: acting with the weights of %s", agent_.c_str(), checkpoint.c_str());
  }

  action_pub_ = nh_.advertise<Action>("action", 10);
  if (publish_experience_) experience_pub_ = nh_.advertise<Experience>("experience", 100);
  stats_pub_ = nh_.advertise<EpisodeStats>("episode_stats", 10);
  if (kind_ == PolicyKind::kNetwork && (!greedy_ || checkpoint.empty()))
    weights_sub_ = nh_.subscribe(p.text("weights_topic", "/learner/policy_weights"), 1, &ActorRos::onWeights, this);
  if (sync_with_learner_)
    train_stats_sub_ = nh_.subscribe(p.text("train_stats_topic", "/learner/train_stats"), 10, &ActorRos::onTrainStats,
                                     this, ros::TransportHints().tcpNoDelay());

  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  image_sub_.subscribe(nh_, "camera/rgb/image_raw", 5, hints);
  image_sub_.registerCallback(&ActorRos::onImage, this);
  reward_sub_.subscribe(nh_, "reward", 5, hints);
  odom_sub_.subscribe(nh_, "odom", 5, hints);
  if (kind_ == PolicyKind::kReactive) {
    depth_sub_.subscribe(nh_, "camera/depth/image_raw", 5, hints);
    sync_depth_ = std::make_unique<SyncDepth>(valid_images_, reward_sub_, odom_sub_, depth_sub_, 10);
    sync_depth_->registerCallback(&ActorRos::onStep, this);
  } else {
    sync_ = std::make_unique<Sync>(valid_images_, reward_sub_, odom_sub_, 10);
    sync_->registerCallback(&ActorRos::onStepWithoutDepth, this);
  }
  if (kind_ == PolicyKind::kNetwork)
    ROS_INFO("actor %s: %s policy (%s), %s, episodes of at most %d steps", agent_.c_str(), algorithm_.name.c_str(),
             algorithm_.network.signature().c_str(), greedy_ ? "greedy" : "exploring", limits_.max_steps);
  else
    ROS_INFO("actor %s: %s reference policy, episodes of at most %d steps", agent_.c_str(), kind.c_str(),
             limits_.max_steps);
}

std::string ActorRos::checkImage(const sensor_msgs::Image& img, int expected_width, int expected_height) {
  if (img.encoding != sensor_msgs::image_encodings::RGB8) return "encoding '" + img.encoding + "' is not rgb8";
  if (img.width == 0 || img.height == 0) return "the image is empty";
  if ((expected_width && static_cast<int>(img.width) != expected_width) ||
      (expected_height && static_cast<int>(img.height) != expected_height))
    return "size " + std::to_string(img.width) + "x" + std::to_string(img.height) + " is not the camera's " +
           std::to_string(expected_width) + "x" + std::to_string(expected_height);
  if (img.step < img.width * 3 || img.data.size() < static_cast<size_t>(img.step) * img.height)
    return "data holds " + std::to_string(img.data.size()) + " bytes, fewer than step x height";
  return {};
}

void ActorRos::onImage(const sensor_msgs::Image::ConstPtr& image) {
  const std::string problem = checkImage(*image, expected_width_, expected_height_);
  if (!problem.empty()) {
    ROS_ERROR_THROTTLE(1.0, "actor %s: skipping camera image of stamp %.3f: %s", agent_.c_str(),
                       image->header.stamp.toSec(), problem.c_str());
    return;
  }
  valid_images_.add(image);
}

bool ActorRos::start() {
  const std::string service = nh_.resolveName("reset");
  if (!ros::service::waitForService(service, ros::Duration(60.0))) {
    ROS_FATAL("actor %s: no reset service at %s after 60 s", agent_.c_str(), service.c_str());
    return false;
  }
  // The sim must hear the first action (an action sent before its subscription is up is lost, and
  // the episode would start over), and an evaluation waits for its report and recorder, so that
  // they see the first flight whole.
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  auto waitForSubscribers = [&](const ros::Publisher& pub, uint32_t n) {
    while (pub.getNumSubscribers() < n && ros::ok()) {
      if (ros::WallTime::now() > deadline) {
        ROS_FATAL("actor %s: %u of the %u expected subscribers of %s after 30 s", agent_.c_str(),
                  pub.getNumSubscribers(), n, pub.getTopic().c_str());
        return false;
      }
      ros::WallDuration(0.02).sleep();
    }
    return true;
  };
  const uint32_t recorder = wait_for_recorder_ ? 1 : 0;
  if (!waitForSubscribers(action_pub_, 1 + recorder) ||
      (publish_experience_ && !waitForSubscribers(experience_pub_, recorder)) ||
      !waitForSubscribers(stats_pub_, static_cast<uint32_t>(episode_stats_listeners_) + recorder))
    return false;
  reset_ = nh_.serviceClient<ResetEpisode>("reset", true);
  timer_ = nh_.createWallTimer(ros::WallDuration(0.25), [this](const ros::WallTimerEvent&) { onTimer(); });
  return reset();
}

bool ActorRos::reset() {
  last_progress_ = ros::WallTime::now();
  ResetEpisode srv;
  srv.request.start_index = start_index_;
  if (!reset_.isValid()) reset_ = nh_.serviceClient<ResetEpisode>("reset", true);
  if (!reset_.call(srv) || !srv.response.success) {
    ROS_ERROR_THROTTLE(1.0, "actor %s: reset failed: %s", agent_.c_str(),
                       srv.response.message.empty() ? "the service call failed" : srv.response.message.c_str());
    reset_ = ros::ServiceClient();  // reconnect next time
    return false;
  }
  state_ = learner::RecurrentState{};  // the LSTM starts every episode from zeros
  in_episode_ = false;                 // until its first observation arrives
  return true;
}

void ActorRos::onTimer() {
  if (done_) return;
  const bool learner_seen = have_weights_ || have_stats_;
  const bool learner_there = weights_sub_.getNumPublishers() > 0 || train_stats_sub_.getNumPublishers() > 0;
  if (learner_seen && !learner_there && !learner_gone_) {
    learner_gone_ = true;
    ROS_WARN("actor %s: the learner is gone; acting on policy version %u until it is back", agent_.c_str(),
             policy_version_);
  } else if (learner_gone_ && learner_there) {
    learner_gone_ = false;
    ROS_INFO("actor %s: the learner is back", agent_.c_str());
  }
  if (pending_image_ && !throttled()) process();
  // Lock-step has no clock of its own: without an observation for 1 s (and not waiting for the
  // learner), something was missed; start a new episode.
  if (!pending_image_ && (ros::WallTime::now() - last_progress_).toSec() > 1.0) {
    ROS_WARN_THROTTLE(5.0, "actor %s: no observation for 1 s (is the sim running and its camera published?); "
                           "resetting", agent_.c_str());
    reset();
  }
}

bool ActorRos::throttled() const {
  if (!sync_with_learner_ || !have_stats_ || learner_gone_) return false;
  if (max_iterations_ > 0 && static_cast<int64_t>(last_stats_.env_steps) >= max_iterations_) return true;  // done
  const auto& u = algorithm_.update;
  const int64_t env = static_cast<int64_t>(last_stats_.env_steps + (iteration_ - iteration_at_stats_));
  const int64_t allowed = algorithm_.exploration.wait_before_train +
                          static_cast<int64_t>(last_stats_.updates) * u.train_interval + max_lead_;
  return env >= allowed;
}

double ActorRos::greedyProbability() const {
  if (greedy_) return 1.0;
  const int64_t t = have_weights_ ? static_cast<int64_t>(weights_env_steps_ + (iteration_ - iteration_at_weights_))
                                  : static_cast<int64_t>(iteration_);
  return learner::greedyProbability(algorithm_.exploration, t);
}

void ActorRos::onWeights(const PolicyWeights::ConstPtr& msg) {
  if (msg->architecture != algorithm_.network.signature()) {
    ROS_ERROR_THROTTLE(10.0, "actor %s: ignoring policy weights of architecture '%s'; this actor runs '%s'",
                       agent_.c_str(), msg->architecture.c_str(), algorithm_.network.signature().c_str());
    return;
  }
  try {
    policy_->loadWeights(std::string(msg->data.begin(), msg->data.end()));
  } catch (const std::exception& e) {
    ROS_ERROR("actor %s: ignoring policy weights version %u: %s", agent_.c_str(), msg->version, e.what());
    return;
  }
  policy_version_ = msg->version;
  weights_env_steps_ = msg->env_steps;
  iteration_at_weights_ = iteration_;
  have_weights_ = true;
}

void ActorRos::onTrainStats(const TrainStats::ConstPtr& msg) {
  last_stats_ = *msg;
  iteration_at_stats_ = iteration_;
  have_stats_ = true;
  if (pending_image_ && !throttled()) process();
}

void ActorRos::onStepWithoutDepth(const sensor_msgs::Image::ConstPtr& image, const StepReward::ConstPtr& reward,
                                  const nav_msgs::Odometry::ConstPtr& odom) {
  onStep(image, reward, odom, nullptr);
}

void ActorRos::onStep(const sensor_msgs::Image::ConstPtr& image, const StepReward::ConstPtr& reward,
                      const nav_msgs::Odometry::ConstPtr& odom, const sensor_msgs::Image::ConstPtr& depth) {
  pending_image_ = image;
  pending_reward_ = reward;
  pending_odom_ = odom;
  pending_depth_ = depth;
  last_progress_ = ros::WallTime::now();
  if (!throttled()) process();
}

void ActorRos::process() {
  if (done_) return;
  const sensor_msgs::Image::ConstPtr image = pending_image_;
  const StepReward::ConstPtr r = pending_reward_;
  const nav_msgs::Odometry::ConstPtr odom = pending_odom_;
  const sensor_msgs::Image::ConstPtr depth = pending_depth_;
  pending_image_.reset(), pending_reward_.reset(), pending_odom_.reset(), pending_depth_.reset();
  last_progress_ = ros::WallTime::now();
  const auto& pos = odom->pose.pose.position;
  const Eigen::Vector3d position(pos.x, pos.y, pos.z);
  const double now = ros::WallTime::now().toSec();

  if (r->step == 0) {
    tracker_.start(r->episode, position, now);
    in_episode_ = true;
  } else if (!in_episode_ || r->episode != tracker_.episode()) {
    return;  // an observation of an episode this actor did not start (e.g. before its reset)
  }
  actor::EndReason end = actor::EndReason::kNone;
  if (r->step > 0) end = tracker_.observe(r->reward, r->crash, r->collision, position, limits_);

  if (policy_ || publish_experience_)  // the network's input; a reference policy alone needs none
    actor::resizeRgb(image->data.data(), image->data.size(), image->width, image->height, image->step,
                     algorithm_.network.input_size, pixels_);
  Experience exp;
  const bool recurrent = policy_ && algorithm_.network.recurrent;
  if (publish_experience_) {
    exp.header = r->header;
    exp.agent = agent_;
    exp.episode = r->episode;
    exp.step = r->step;
    exp.observation.header = image->header;
    exp.observation.encoding = sensor_msgs::image_encodings::RGB8;
    exp.observation.width = exp.observation.height = algorithm_.network.input_size;
    exp.observation.step = algorithm_.network.input_size * 3;
    exp.observation.data = pixels_;
    exp.reward = r->step == 0 ? 0.0f : r->reward;
    exp.terminal = end == actor::EndReason::kCrash || end == actor::EndReason::kCollision;
    exp.truncated = end == actor::EndReason::kTimeout || end == actor::EndReason::kDistance;
    exp.policy_version = policy_version_;
    if (recurrent && state_.defined()) {
      const torch::Tensor h = state_.h.flatten().contiguous(), c = state_.c.flatten().contiguous();
      exp.recurrent_h.assign(h.data_ptr<float>(), h.data_ptr<float>() + h.numel());
      exp.recurrent_c.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
    } else if (recurrent) {
      exp.recurrent_h.assign(algorithm_.network.lstm_units, 0.0f);
      exp.recurrent_c.assign(algorithm_.network.lstm_units, 0.0f);
    }
  }

  if (end != actor::EndReason::kNone) {
    if (publish_experience_) {
      exp.action = Experience::NO_ACTION;
      exp.greedy_probability = static_cast<float>(greedyProbability());
      experience_pub_.publish(exp);
    }
    EpisodeStats s;
    s.header = r->header;
    s.agent = agent_;
    s.episode = r->episode;
    s.steps = tracker_.steps();
    s.iteration = iteration_;
    s.cumulative_reward = tracker_.cumulativeReward();
    s.safe_flight_distance_m = tracker_.distance();
    s.end_reason = end == actor::EndReason::kCrash       ? EpisodeStats::END_CRASH
                   : end == actor::EndReason::kCollision ? EpisodeStats::END_COLLISION
                   : end == actor::EndReason::kTimeout   ? EpisodeStats::END_TIMEOUT
                                                         : EpisodeStats::END_DISTANCE;
    s.wall_time_s = tracker_.wallTime(now);
    s.time_per_metre_s = tracker_.timePerMetre(now);
    s.greedy_probability = static_cast<float>(greedyProbability());
    s.policy_version = policy_version_;
    s.memory_rss_bytes = residentBytes();
    stats_pub_.publish(s);
    ++episodes_done_;
    if (max_episodes_ > 0 && static_cast<int>(episodes_done_) >= max_episodes_) {
      ROS_INFO("actor %s: %u episodes flown; done", agent_.c_str(), episodes_done_);
      done_ = true;
      if (exit_when_done_) ros::shutdown();
      return;
    }
    reset();
    return;
  }

  const double p_greedy = greedyProbability();
  Action a;
  a.header = r->header;
  a.episode = r->episode;
  a.step = r->step;
  if (policy_) {
    const bool noise = algorithm_.network.noise_when_acting && !greedy_ &&
                       static_cast<int64_t>(weights_env_steps_) < algorithm_.network.feature_noise_until;
    const learner::ActResult act = policy_->act(pixels_.data(), state_, p_greedy, noise);
    a.index = static_cast<uint16_t>(act.action);
    a.source = act.greedy ? Action::SOURCE_GREEDY : Action::SOURCE_RANDOM;
    a.q_value = act.q_value;
  } else {
    try {
      a.index = static_cast<uint16_t>(referenceAction(depth.get()));
    } catch (const std::exception& e) {
      ROS_ERROR_THROTTLE(1.0, "actor %s: %s; starting a new episode", agent_.c_str(), e.what());
      reset();
      return;
    }
    a.source = kind_ == PolicyKind::kRandom ? Action::SOURCE_RANDOM : Action::SOURCE_SCRIPTED;
    a.q_value = std::numeric_limits<float>::quiet_NaN();
  }
  action_pub_.publish(a);
  ++iteration_;
  if (publish_experience_) {
    exp.action = a.index;
    exp.action_source = a.source;
    exp.greedy_probability = static_cast<float>(p_greedy);
    experience_pub_.publish(exp);
  }
}

int ActorRos::referenceAction(const sensor_msgs::Image* depth_image) {
  if (kind_ == PolicyKind::kRandom)
    return std::uniform_int_distribution<int>(0, algorithm_.network.num_actions - 1)(rng_);
  const sensor_msgs::Image& depth = *depth_image;  // kReactive joins the depth image to every step
  if (depth.encoding != sensor_msgs::image_encodings::TYPE_32FC1)
    throw std::invalid_argument("the depth image's encoding '" + depth.encoding + "' is not 32FC1");
  if (depth.step < depth.width * 4 || depth.data.size() < static_cast<size_t>(depth.step) * depth.height)
    throw std::invalid_argument("the depth image holds fewer bytes than step x height");
  return actor::reactiveAction(reinterpret_cast<const float*>(depth.data.data()), depth.width, depth.height,
                               depth.step, climb_deg_, yaw_deg_, reactive_max_depth_m_);
}

}  // namespace uav_dqn
