#include "actor/actor_ros.h"

#include <algorithm>
#include <filesystem>
#include <functional>

#include <yaml-cpp/yaml.h>

#include <ros/package.h>
#include <sensor_msgs/image_encodings.h>

#include "actor/reference_policy.h"
#include "common/connections.h"
#include "common/depth_image.h"
#include "common/params.h"
#include "common/run_dir.h"
#include "common/wall_throttle.h"
#include "evaluation/listeners.h"
#include "sim/renderer.h"
#include "common/process.h"
#include "uav_dqn/Action.h"
#include "uav_dqn/EpisodeStats.h"
#include "uav_dqn/Experience.h"
#include "uav_dqn/ResetEpisode.h"

namespace uav_dqn {
namespace fs = std::filesystem;

ActorRos::ActorRos(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh) {
  const Params p(pnh);
  std::string ns = nh.getNamespace();
  while (!ns.empty() && ns.front() == '/') ns.erase(ns.begin());
  agent_ = p.text("agent", ns.empty() ? "agent" : ns);
  // A checkpoint that is not there is named first (its algorithm.yaml would be missing too).
  const std::string checkpoint = p.text("checkpoint", "");
  if (!checkpoint.empty() && !fs::exists(checkpoint))
    throw ParamError("parameter " + p.fullName("checkpoint") + ": " + checkpoint +
                     " does not exist (evaluate.launch takes a relative path from the directory roslaunch was started in)");
  algorithm_ = learner::loadLearnerConfig(
      p.text("algorithm", ros::package::getPath("uav_dqn") + "/config/algorithms/improved.yaml"));
  learner::overridePrecision(algorithm_, p.text("precision", ""));  // acting in the learner's precision
  limits_.max_steps = p.integer("max_episode_steps", 1000, 1, 100'000'000);
  limits_.distance_cap_m = p.number("distance_cap_m", 0.0, 0.0, 1e7);
  const std::string kind = p.text("policy", "network");
  if (kind == "random") kind_ = PolicyKind::kRandom;
  else if (kind == "reactive" || kind == "gap") kind_ = PolicyKind::kReference;  // rules on the depth image
  else if (kind != "network")
    throw ParamError("parameter " + p.fullName("policy") + " is '" + kind + "'; use network, random, reactive or gap");
  actor::ActorConfig core;
  core.kind = kind_;
  // A reference policy is a fixed rule: greedy, no exploration schedule, no learner.
  greedy_ = kind_ != PolicyKind::kNetwork || p.flag("greedy", false);
  publish_experience_ = p.flag("publish_experience", !greedy_);
  sync_with_learner_ = kind_ == PolicyKind::kNetwork && p.flag("sync_with_learner", !greedy_);
  max_lead_ = p.integer("max_lead_iterations", 200, 1, 100'000'000);
  max_episodes_ = p.integer("max_episodes", 0, 0, 100'000'000);
  exit_when_done_ = p.flag("exit_when_done", true);
  // An evaluation's recorder and report, waited for before the first flight (evaluate.launch).
  listeners_ = evaluation::Listeners::fromParams(pnh, nh_);
  max_iterations_ = static_cast<int64_t>(p.number("max_iterations", 0, 0, 1e12));
  start_index_ = p.integer("start_index", ResetEpisode::Request::RANDOM_START, -1, 1 << 20);
  // Episode i (counting the episodes this actor finished) starts at the sim's draw i, a function of
  // (the sim's seed, i) alone: the same seed gives the same starts (and looks) whatever start-up
  // retries or watchdog resets came before, and flight i starts at the same pose for every policy.
  // false: the sim's own draw per reset (its episode counter). A start_index >= 0 overrides both.
  drawn_starts_ = p.flag("drawn_starts", true);
  expected_width_ = p.integer("image_width_px", 0, 0, sim::CameraModel::kMaxPixels);
  expected_height_ = p.integer("image_height_px", 0, 0, sim::CameraModel::kMaxPixels);
  const int seed = p.integer("seed", 0, 0, std::numeric_limits<int>::max());
  if (kind_ == PolicyKind::kNetwork && checkpoint.empty() && p.flag("require_checkpoint", false))
    throw ParamError("parameter " + p.fullName("checkpoint") + " is empty: give a trained policy (checkpoint:=RUN/"
                     "checkpoint.pt), or fly a reference policy (policy:=random or policy:=reactive)");
  if (kind_ != PolicyKind::kNetwork && !checkpoint.empty())
    throw ParamError("parameter " + p.fullName("checkpoint") + " is set but the " + kind + " policy uses no network");
  // The rule flies a reference policy's episodes, and an exploring network's demonstrations
  // (the algorithm's demonstrations: the gap rule's).
  const bool demonstrations = kind_ == PolicyKind::kNetwork && !greedy_ && algorithm_.demonstrations.on();
  uses_rule_ = kind_ == PolicyKind::kReference || demonstrations;
  gap_rule_ = kind == "gap" || demonstrations;
  if (uses_rule_) {
    reactive_max_depth_m_ = static_cast<float>(p.number("reactive_max_depth_m", 10.0, 0.1, 1000.0));
    gap_.max_depth_m = reactive_max_depth_m_;
    // The camera preset's field of view, where sim.launch loads it (the sim's own key and default).
    gap_.hfov_rad = Params(nh).number("sim/camera/hfov_deg", sim::CameraModel{}.hfov_rad * 180.0 / M_PI, 1.0, 179.0) *
                    M_PI / 180.0;
    ROS_INFO("actor %s: the %s rule on a %.1f degree field of view%s", agent_.c_str(), gap_rule_ ? "gap" : "reactive",
             gap_.hfov_rad * 180.0 / M_PI,
             demonstrations ? (", demonstrating " + std::to_string(static_cast<int>(std::lround(
                                  100 * algorithm_.demonstrations.episode_share))) + " % of the episodes").c_str()
                            : "");
  }
  // The sim's action grid must give the network's (or the reference rule's) actions. A reference
  // policy needs the grid; a network checks it where a sim publishes one (a real drone has none).
  const Params sim(ros::NodeHandle(nh, "sim"));
  climb_deg_ = sim.numbers("actions/climb_angles_deg", {});
  yaw_deg_ = sim.numbers("actions/yaw_angles_deg", {});
  const bool grid_known = !climb_deg_.empty() || !yaw_deg_.empty();
  if ((uses_rule_ || grid_known) &&
      climb_deg_.size() * yaw_deg_.size() != static_cast<size_t>(algorithm_.network.num_actions))
    throw ParamError("the sim's action grid (" + sim.fullName("actions/climb_angles_deg") + " x " +
                     sim.fullName("actions/yaw_angles_deg") + ": " + std::to_string(climb_deg_.size()) + " x " +
                     std::to_string(yaw_deg_.size()) + ") does not give the algorithm's " +
                     std::to_string(algorithm_.network.num_actions) + " actions");
  learner::tuneProcess(1);

  core.greedy = greedy_;
  core.experience = publish_experience_;
  core.limits = limits_;
  core.seed = static_cast<uint64_t>(seed);
  core_ = std::make_unique<actor::ActorCore>(algorithm_, core);
  if (!checkpoint.empty()) {
    core_->loadCheckpoint(checkpoint);
    ROS_INFO("actor %s: acting with the weights of %s", agent_.c_str(), checkpoint.c_str());
    // The sim's action grid must be the one the policy was trained with (an unreadable
    // training.yaml throws, naming it).
    if (const std::string why = actionsMismatch(checkpoint, sim.text("actions/name", "")); !why.empty())
      throw ParamError(why);
    // A policy flies what it learned from: a camera other than its training's, said at the start.
    const evaluation::CameraNote note = evaluation::cameraNote(checkpoint, p.text("camera_preset", ""));
    if (note.warning) ROS_WARN("actor %s: %s", agent_.c_str(), note.text.c_str());
    else if (!note.text.empty()) ROS_INFO("actor %s: %s", agent_.c_str(), note.text.c_str());
  }

  action_pub_ = nh_.advertise<Action>("action", 10);
  if (publish_experience_) experience_pub_ = nh_.advertise<Experience>("experience", 100);
  stats_pub_ = nh_.advertise<EpisodeStats>("episode_stats", 10);
  if (kind_ == PolicyKind::kNetwork && (!greedy_ || checkpoint.empty()))
    subscribeWeights(p.text("weights_topic", "/learner/policy_weights"));
  if (sync_with_learner_)
    train_stats_sub_ = nh_.subscribe(p.text("train_stats_topic", "/learner/train_stats"), 10, &ActorRos::onTrainStats,
                                     this, ros::TransportHints().tcpNoDelay());

  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  image_sub_.subscribe(nh_, "camera/rgb/image_raw", 5, hints);
  image_sub_.registerCallback(&ActorRos::onImage, this);
  reward_sub_.subscribe(nh_, "reward", 5, hints);
  odom_sub_.subscribe(nh_, "odom", 5, hints);
  step_info_sub_ = nh_.subscribe("step_info", 10, &ActorRos::onStepInfo, this, hints);
  // The depth image joins each step for a reference rule (it steers by it) and for a network
  // that sees depth (network.input depth or rgbd).
  needs_depth_ = uses_rule_ || algorithm_.network.input != "rgb";
  if (needs_depth_) {
    depth_sub_.subscribe(nh_, "camera/depth/image_raw", 5, hints);
    sync_depth_ = std::make_unique<SyncDepth>(valid_images_, reward_sub_, odom_sub_, depth_sub_, 10);
    sync_depth_->registerCallback(&ActorRos::onStep, this);
  } else {
    sync_ = std::make_unique<Sync>(valid_images_, reward_sub_, odom_sub_, 10);
    sync_->registerCallback(&ActorRos::onStepWithoutDepth, this);
  }
  if (kind_ == PolicyKind::kNetwork)
    ROS_INFO("actor %s: %s policy (%s, %s arithmetic), %s, episodes of at most %d steps", agent_.c_str(),
             algorithm_.name.c_str(), algorithm_.network.signature().c_str(),
             learner::precisionName(learner::resolvePrecision(algorithm_.network.precision)),
             greedy_ ? "greedy" : "exploring", limits_.max_steps);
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

Experience ActorRos::experienceOf(const actor::Decision& d, const StepReward& r, const sensor_msgs::Image& image,
                                  const std::string& agent, const learner::NetworkConfig& net, uint32_t policy_version) {
  Experience exp;
  exp.header = r.header;
  exp.agent = agent;
  exp.episode = r.episode;
  exp.step = r.step;
  exp.observation.header = image.header;
  exp.observation.encoding = net.encoding();
  exp.observation.width = exp.observation.height = net.input_size;
  exp.observation.step = net.input_size * net.channels();
  exp.observation.data = *d.frame;
  exp.reward = d.reward;
  exp.terminal = d.terminal;
  exp.truncated = d.truncated;
  exp.policy_version = policy_version;
  exp.recurrent_h = d.h;
  exp.recurrent_c = d.c;
  exp.greedy_probability = static_cast<float>(d.greedy_probability);
  const int action = d.kind == actor::Decision::Kind::kAct ? d.action : static_cast<int>(Experience::NO_ACTION);
  exp.action = static_cast<uint16_t>(action);
  return exp;
}

uint8_t ActorRos::actionSource(PolicyKind kind, const actor::Decision& d) {
  if (kind == PolicyKind::kReference || d.demonstration) return Action::SOURCE_SCRIPTED;
  return d.greedy ? Action::SOURCE_GREEDY : Action::SOURCE_RANDOM;
}

void ActorRos::onImage(const sensor_msgs::Image::ConstPtr& image) {
  const std::string problem = checkImage(*image, expected_width_, expected_height_);
  if (!problem.empty()) {
    ROS_ERROR_WALL_THROTTLE(1.0, "actor %s: skipping camera image of stamp %.3f: %s", agent_.c_str(),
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
  // Before the first reset: the sim must hear the first action (an action sent before its
  // subscription is up is lost, and the episode would start over), this actor must hear the first
  // observation (else its watchdog resets after a second), and an evaluation's report and recorder
  // must see the first flight whole. "Connected" as the publishers see it (common/connections.h).
  const ros::WallTime deadline = ros::WallTime::now() + ros::WallDuration(30.0);
  auto waitUntil = [&](const std::function<std::string()>& missing) {
    std::string what;
    while (!(what = missing()).empty() && ros::ok()) {
      if (ros::WallTime::now() > deadline) {
        ROS_FATAL("actor %s: not ready to fly after 30 s: %s", agent_.c_str(), what.c_str());
        return false;
      }
      ros::WallDuration(0.02).sleep();
    }
    return true;
  };
  auto subscribers = [](const ros::Publisher& pub, uint32_t n) {
    return [p = &pub, n] {
      return p->getNumSubscribers() >= n ? std::string()
                                         : std::to_string(p->getNumSubscribers()) + " of the " + std::to_string(n) +
                                               " expected subscribers of " + p->getTopic();
    };
  };
  std::vector<std::string> inputs = {image_sub_.getSubscriber().getTopic(), reward_sub_.getSubscriber().getTopic(),
                                     odom_sub_.getSubscriber().getTopic(), step_info_sub_.getTopic()};
  if (needs_depth_) inputs.push_back(depth_sub_.getSubscriber().getTopic());
  const std::string me = ros::this_node::getName();
  if (!waitUntil(subscribers(action_pub_, 1)) || !waitUntil([&] { return missingConnection(me, inputs); }))
    return false;
  try {
    if (!waitUntil([&] { return listeners_.missing(stats_pub_); })) return false;
  } catch (const std::exception& e) {
    ROS_FATAL("actor %s: parameter %s: %s", agent_.c_str(), ros::names::resolve("~recorder").c_str(), e.what());
    return false;
  }
  reset_ = nh_.serviceClient<ResetEpisode>("reset", true);
  timer_ = nh_.createWallTimer(ros::WallDuration(0.25), [this](const ros::WallTimerEvent&) { onTimer(); });
  return reset();
}

bool ActorRos::reset() {
  last_progress_ = ros::WallTime::now();
  ResetEpisode srv;
  srv.request.start_index =
      start_index_ < 0 && drawn_starts_ ? ResetEpisode::Request::DRAWN_START : start_index_;
  srv.request.draw = core_->episodes();
  if (!reset_.isValid()) reset_ = nh_.serviceClient<ResetEpisode>("reset", true);
  if (!reset_.call(srv) || !srv.response.success) {
    ROS_ERROR_WALL_THROTTLE(1.0, "actor %s: reset failed: %s", agent_.c_str(),
                       srv.response.message.empty() ? "the service call failed" : srv.response.message.c_str());
    reset_ = ros::ServiceClient();  // reconnect next time
    return false;
  }
  last_progress_ = ros::WallTime::now();  // the call may have waited for a world being built
  // A flight ends as a success at the distance cap, or where the world ends for this start.
  // limits_ keeps the configured cap; the core's limits are this episode's.
  const double cap = limits_.distance_cap_m;
  core_->limits().distance_cap_m = cap > 0 && srv.response.reach_m > 0 ? std::min(cap, srv.response.reach_m) : cap;
  core_->startEpisode();  // the LSTM starts every episode from zeros, at the next step-0 observation
  return true;
}

void ActorRos::onStepInfo(const StepInfo::ConstPtr& info) {
  if (info->status == StepInfo::STEPPED) return;
  // The sim's answer to an action that did not step: say why; the watchdog's reset follows.
  last_refusal_ = info->message;
  if (info->status == StepInfo::STALE)
    ROS_WARN_WALL_THROTTLE(5.0, "actor %s: the sim ignored an action: %s", agent_.c_str(), info->message.c_str());
  else
    ROS_ERROR_WALL_THROTTLE(5.0, "actor %s: the sim refused action %d: %s", agent_.c_str(), info->action,
                            info->message.c_str());
}


void ActorRos::onTimer() {
  if (done_) return;
  // Only a learner that was there can be gone: weights loaded from a checkpoint (an evaluation)
  // are no sign of one.
  const bool learner_seen = weights_from_learner_ || have_stats_;
  const bool learner_there = weights_sub_.getNumPublishers() > 0 || train_stats_sub_.getNumPublishers() > 0;
  if (learner_seen && !learner_there && !learner_gone_) {
    learner_gone_ = true;
    ROS_WARN("actor %s: the learner is gone; acting on policy version %u until it is back", agent_.c_str(),
             policy_version_);
  } else if (learner_gone_ && learner_there) {
    learner_gone_ = false;
    ROS_INFO("actor %s: the learner is back", agent_.c_str());
  }
  const double idle_s = (ros::WallTime::now() - last_progress_).toSec();
  // roscpp can leave a connection without the latched message it should get on connecting: seen
  // once in a training, the learner's link to this actor had sent 0 bytes after 18 minutes while a
  // new subscriber got the weights at once. A learner that has published for 10 s and no weights:
  // subscribe again (a new connection, and the latched weights with it).
  if (sync_with_learner_ && !core_->hasWeights()) {
    if (pending_image_ && idle_s > 5.0)
      ROS_WARN_WALL_THROTTLE(10.0, "actor %s: waiting for the learner's first weights on %s", agent_.c_str(),
                             weights_sub_.getTopic().c_str());
    const ros::WallTime now = ros::WallTime::now();
    if (weights_sub_.getNumPublishers() == 0) {
      weights_publisher_since_ = ros::WallTime();
    } else if (weights_publisher_since_.isZero()) {
      weights_publisher_since_ = now;
    } else if ((now - weights_publisher_since_).toSec() > 10.0) {
      ROS_WARN("actor %s: the learner publishes %s but its weights did not come in 10 s; subscribing again",
               agent_.c_str(), weights_sub_.getTopic().c_str());
      subscribeWeights(weights_sub_.getTopic());  // a copy of the name: the old subscription may go
    }
  }
  if (pending_image_ && !throttled()) process();
  // Lock-step has no clock of its own: without an observation for 1 s (and not waiting for the
  // learner), something was missed; start a new episode.
  if (!pending_image_ && idle_s > 1.0) {
    const std::string why = last_refusal_.empty() ? "is the sim running and its camera published?"
                                                  : "the sim's last answer: " + last_refusal_;
    ROS_WARN_WALL_THROTTLE(5.0, "actor %s: no observation for 1 s (%s); resetting", agent_.c_str(), why.c_str());
    last_refusal_.clear();
    reset();
  }
}

bool ActorRos::throttled() const {
  // Training starts on the learner's first (latched) weights: they carry the run's count, which a
  // resumed run continues, and with it the exploration schedule.
  if (sync_with_learner_ && !core_->hasWeights()) return true;
  if (!sync_with_learner_ || !have_stats_ || learner_gone_) return false;
  if (max_iterations_ > 0 && static_cast<int64_t>(last_stats_.env_steps) >= max_iterations_) return true;  // done
  const auto& u = algorithm_.update;
  const int64_t env = static_cast<int64_t>(last_stats_.env_steps + (core_->iterations() - iteration_at_stats_));
  const int64_t allowed = algorithm_.exploration.wait_before_train +
                          static_cast<int64_t>(last_stats_.updates) * u.train_interval + max_lead_;
  return env >= allowed;
}

void ActorRos::subscribeWeights(const std::string& topic) {
  weights_sub_.shutdown();  // this node's only subscription of the topic: its connections close
  weights_sub_ = nh_.subscribe(topic, 1, &ActorRos::onWeights, this);
  weights_publisher_since_ = ros::WallTime();
}

void ActorRos::onWeights(const PolicyWeights::ConstPtr& msg) {
  if (msg->architecture != algorithm_.network.signature()) {
    ROS_ERROR_WALL_THROTTLE(10.0, "actor %s: ignoring policy weights of architecture '%s'; this actor runs '%s'",
                       agent_.c_str(), msg->architecture.c_str(), algorithm_.network.signature().c_str());
    return;
  }
  try {
    core_->loadWeights(std::string(msg->data.begin(), msg->data.end()), msg->env_steps);
  } catch (const std::exception& e) {
    ROS_ERROR("actor %s: ignoring policy weights version %u: %s", agent_.c_str(), msg->version, e.what());
    return;
  }
  policy_version_ = msg->version;
  weights_from_learner_ = true;
  if (pending_image_ && !throttled()) process();
}

void ActorRos::onTrainStats(const TrainStats::ConstPtr& msg) {
  last_stats_ = *msg;
  iteration_at_stats_ = core_->iterations();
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

  actor::Observation o;
  o.episode = r->episode, o.step = r->step;
  o.rgb = image->data.data(), o.rgb_bytes = image->data.size();
  o.width = static_cast<int>(image->width), o.height = static_cast<int>(image->height);
  o.row_bytes = static_cast<int>(image->step);
  o.reward = r->reward, o.crash = r->crash, o.collision = r->collision;
  const auto& pos = odom->pose.pose.position;
  o.position = Eigen::Vector3d(pos.x, pos.y, pos.z);
  o.wall_time_s = ros::WallTime::now().toSec();
  actor::Decision d;
  try {
    if (depth) o.depth = depthView(*depth);  // needs_depth_: the reference rule's or the network's
    if (kind_ == PolicyKind::kReference || core_->demonstrating()) o.reference_action = referenceAction(o.depth);
    d = core_->step(o);
  } catch (const std::exception& e) {
    ROS_ERROR_WALL_THROTTLE(1.0, "actor %s: %s; starting a new episode", agent_.c_str(), e.what());
    reset();
    return;
  }
  if (d.kind == actor::Decision::Kind::kIgnore) return;

  Experience exp;
  if (d.has_experience) exp = experienceOf(d, *r, *image, agent_, algorithm_.network, policy_version_);

  if (d.kind == actor::Decision::Kind::kEnd) {
    if (d.has_experience) experience_pub_.publish(exp);
    EpisodeStats s;
    s.header = r->header;
    s.agent = agent_;
    s.episode = r->episode;
    s.steps = d.steps;
    s.iteration = core_->runIterations();
    s.cumulative_reward = d.cumulative_reward;
    s.safe_flight_distance_m = d.distance_m;
    s.end_reason = d.end == actor::EndReason::kCrash       ? EpisodeStats::END_CRASH
                   : d.end == actor::EndReason::kCollision ? EpisodeStats::END_COLLISION
                   : d.end == actor::EndReason::kTimeout   ? EpisodeStats::END_TIMEOUT
                                                           : EpisodeStats::END_DISTANCE;
    s.wall_time_s = d.wall_time_s;
    s.time_per_metre_s = d.time_per_metre_s;
    s.greedy_probability = static_cast<float>(d.greedy_probability);
    s.policy_version = policy_version_;
    s.memory_rss_bytes = residentBytes();
    stats_pub_.publish(s);
    if (max_episodes_ > 0 && static_cast<int>(core_->episodes()) >= max_episodes_) {
      ROS_INFO("actor %s: %u episodes flown; done", agent_.c_str(), core_->episodes());
      done_ = true;
      if (exit_when_done_) ros::shutdown();
      return;
    }
    reset();
    return;
  }

  Action a;
  a.header = r->header;
  a.episode = r->episode;
  a.step = r->step;
  a.index = static_cast<uint16_t>(d.action);
  a.source = actionSource(kind_, d);
  a.q_value = d.q_value;
  action_pub_.publish(a);
  if (d.has_experience) {
    exp.action_source = a.source;
    experience_pub_.publish(exp);
  }
}

actor::ImageView ActorRos::depthView(const sensor_msgs::Image& depth) {
  const std::string why = depthInMetres(depth, depth_m_);
  if (!why.empty()) throw std::invalid_argument("the depth image was refused: " + why);
  return {reinterpret_cast<const uint8_t*>(depth_m_.data()), depth_m_.size() * 4, static_cast<int>(depth.width),
          static_cast<int>(depth.height), static_cast<int>(depth.width) * 4};
}

int ActorRos::referenceAction(const actor::ImageView& depth) const {
  const float* d = reinterpret_cast<const float*>(depth.data);
  if (gap_rule_) return actor::gapAction(d, depth.width, depth.height, depth.step, climb_deg_, yaw_deg_, gap_);
  return actor::reactiveAction(d, depth.width, depth.height, depth.step, climb_deg_, yaw_deg_, reactive_max_depth_m_);
}

}  // namespace uav_dqn
