// policy_node: flies a trained policy from a live camera, outside the simulator's lock-step loop
// (deploy.launch; docs/ros.md, "Flying a real drone"). Each camera image (image_transport, any
// size; rgb8, bgr8, rgba8, bgra8 or mono8) is preprocessed as the actor does in training and runs
// the policy (a policy that sees depth, network.input depth, acts on each depth image instead,
// and one that sees rgbd on each camera image with the newest depth image), its LSTM state carried from frame to frame (reset when the node is enabled); a timer
// streams geometry_msgs/TwistStamped velocity setpoints in the body frame at ~rate_hz whatever the
// camera's rate (and each camera image gets one at once, whatever the state), as PX4's offboard mode (MAVROS setpoint_velocity/cmd_vel) wants them: in the
// vehicle's local frame by default (~setpoint_frame local: MAVROS's default reading, the heading
// from ~odom; zero twist without fresh odometry), or in the body frame (body: MAVROS's
// setpoint_velocity/mav_frame must then be BODY_NED).
// Fails safe: zero twist (hover) while disabled (the start), while the newest image is older than
// ~image_timeout_s or failed preprocessing, and (with ~depth_stop) while the depth image's central
// window is closer than the reward's crash threshold; each change of that state is logged once.
// With ~position_setpoint it also streams geometry_msgs/PoseStamped position setpoints in the
// odometry frame (MAVROS setpoint_position/local): the next step's pose from the newest odometry
// while flying, and the pose where it stopped flying (hold) otherwise.
// The field of view comes from each camera's camera_info (beside its image topic): an image wider
// than the training camera's (~trained_camera, else training.yaml's beside the checkpoint) is
// cropped to its view before preprocessing (deploy::trainedView); a narrower one is flown whole,
// with a warning. ~input shows what the network sees.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TwistStamped.h>
#include <image_transport/camera_common.h>
#include <image_transport/image_transport.h>
#include <nav_msgs/Odometry.h>
#include <ros/package.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <sensor_msgs/image_encodings.h>
#include <std_msgs/Bool.h>
#include <std_msgs/Float32MultiArray.h>
#include <std_msgs/Int32.h>
#include <std_srvs/SetBool.h>
#include <visualization_msgs/Marker.h>
#include <yaml-cpp/yaml.h>

#include "actor/episode.h"
#include "common/depth_image.h"
#include "common/params.h"
#include "common/run_dir.h"
#include "deploy/setpoint.h"
#include "learner/config.h"
#include "learner/policy.h"
#include "reward/reward.h"
#include "reward/reward_params.h"
#include "sim/camera_preset.h"

namespace fs = std::filesystem;
using namespace uav_dqn;

namespace {

// Why the node streams what it streams; every change is logged once.
enum class State { kDisabled, kNoImage, kStale, kBadImage, kDepthStop, kNoOdometry, kFlying };

const char* describe(State s) {
  switch (s) {
    case State::kDisabled: return "disabled: streaming zero twist until enabled";
    case State::kNoImage: return "enabled, waiting for a camera image: zero twist";
    case State::kStale: return "the newest camera image is older than image_timeout_s: zero twist (hover)";
    case State::kBadImage: return "the newest camera image failed preprocessing: zero twist (hover)";
    case State::kDepthStop: return "depth stop: the depth ahead is under the crash threshold: zero twist (hover)";
    case State::kNoOdometry:
      return "no odometry newer than image_timeout_s: local-frame setpoints need the heading: zero twist (hover)";
    case State::kFlying: return "flying the policy";
  }
  return "?";
}

class PolicyNode {
 public:
  PolicyNode(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), it_(nh) {
    const Params p(pnh);
    const std::string checkpoint = p.text("checkpoint", "");
    if (checkpoint.empty())
      throw ParamError("parameter " + p.fullName("checkpoint") + " is empty: give a trained policy (a run's checkpoint.pt or an exported policy.pt)");
    if (!fs::exists(checkpoint))
      throw ParamError("parameter " + p.fullName("checkpoint") + ": " + checkpoint + " does not exist");
    std::string algorithm = p.text("algorithm", "");
    if (algorithm.empty()) algorithm = (fs::path(checkpoint).parent_path() / "algorithm.yaml").string();
    learner::LearnerConfig cfg = learner::loadLearnerConfig(algorithm);
    learner::overridePrecision(cfg, p.text("precision", ""));
    net_ = cfg.network;
    input_size_ = net_.input_size;
    actions_.climb_deg = p.numbers("actions/climb_angles_deg", actions_.climb_deg);
    actions_.yaw_deg = p.numbers("actions/yaw_angles_deg", actions_.yaw_deg);
    actions_.step_m = p.number("actions/step_length_m", actions_.step_m, 0.001, 10.0);
    actions_.validate();
    // The grid it was trained with: deploy.launch's actions:= against its training.yaml (an
    // unreadable one throws, naming it).
    if (const std::string why = actionsMismatch(checkpoint, p.text("actions/name", "")); !why.empty())
      throw ParamError(why);
    if (actions_.size() != cfg.network.num_actions)
      throw ParamError("the action grid (" + std::to_string(actions_.size()) + " actions: " + p.fullName("actions") +
                       ") does not match the policy's " + std::to_string(cfg.network.num_actions) + " outputs");
    limits_.speed_mps = p.number("speed_mps", 0.5, 0.01, 20.0);
    limits_.max_speed_mps = p.number("max_speed_mps", 1.0, 0.01, 20.0);
    limits_.max_climb_mps = p.number("max_climb_mps", 0.5, 0.01, 10.0);
    limits_.max_yaw_rate_rad = p.number("max_yaw_rate_deg_s", 60.0, 1.0, 720.0) * M_PI / 180.0;
    limits_.validate();
    const double rate = p.number("rate_hz", 20.0, 2.5, 1000.0);  // PX4's offboard mode needs more than 2 Hz
    timeout_s_ = p.number("image_timeout_s", 0.5, 0.01, 60.0);
    frame_id_ = p.text("frame_id", "base_link");
    // local (MAVROS setpoint_velocity's default): the body-frame command rotated into the vehicle's
    // local frame by the heading from odometry, stamped in the odometry's frame; body: in frame_id
    // (MAVROS needs its setpoint_velocity/mav_frame parameter set to BODY_NED for that).
    const std::string frame = p.text("setpoint_frame", "local");
    if (frame != "local" && frame != "body")
      throw ParamError("parameter " + p.fullName("setpoint_frame") + " must be local or body, got '" + frame + "'");
    local_frame_ = frame == "local";
    policy_ = std::make_unique<learner::Policy>(cfg.network, 0);
    policy_->loadCheckpointWeights(checkpoint);  // throws CheckpointError naming the file
    loadTrainedCamera(p.text("trained_camera", ""), checkpoint);

    const bool sees_depth = net_.input != "rgb";
    if (sees_depth && !p.flag("depth_stop", false))
      throw ParamError("the policy sees depth (network.input " + net_.input + "): give its depth image topic (deploy.launch depth:=TOPIC)");
    if (net_.input != "depth") {
      image_sub_ = it_.subscribe("image", 2, &PolicyNode::onImage, this);
      image_view_.name = image_sub_.getTopic();
      image_info_sub_ = nh_.subscribe<sensor_msgs::CameraInfo>(
          image_transport::getCameraInfoTopic(image_sub_.getTopic()), 2,
          [this](const sensor_msgs::CameraInfo::ConstPtr& m) { onInfo(*m, image_view_); });
    }
    if (p.flag("depth_stop", false)) {
      // The reward's thresholds, from the file the reward node reads (deploy.launch loads it into ~reward).
      const reward::RewardConfig rc = readRewardConfig(Params(ros::NodeHandle(pnh, "reward")));
      reward_ = std::make_unique<reward::DepthReward>(rc);
      ROS_INFO("policy_node: depth stop with the reward's window %.2f x %.2f, thresh %.2f m, lambda %.3f, crash below %.4f",
               rc.window_width_fraction, rc.window_height_fraction, rc.thresh_m, rc.trim_fraction, rc.crash_threshold);
      depth_sub_ = it_.subscribe("depth", 2, &PolicyNode::onDepth, this);
      depth_view_.name = depth_sub_.getTopic();
      depth_info_sub_ = nh_.subscribe<sensor_msgs::CameraInfo>(
          image_transport::getCameraInfoTopic(depth_sub_.getTopic()), 2,
          [this](const sensor_msgs::CameraInfo::ConstPtr& m) { onInfo(*m, depth_view_); });
    }
    cmd_pub_ = nh_.advertise<geometry_msgs::TwistStamped>("cmd_vel", 10);
    const bool position = p.flag("position_setpoint", false);
    if (position || local_frame_) odom_sub_ = nh_.subscribe<nav_msgs::Odometry>("odom", 10, &PolicyNode::onOdom, this);
    if (position) pose_pub_ = nh_.advertise<geometry_msgs::PoseStamped>("setpoint_position", 10);
    action_pub_ = pnh.advertise<std_msgs::Int32>("action", 10);
    q_pub_ = pnh.advertise<std_msgs::Float32MultiArray>("q_values", 10);
    marker_pub_ = pnh.advertise<visualization_msgs::Marker>("direction", 10);
    input_pub_ = pnh.advertise<sensor_msgs::Image>("input", 1);
    enable_sub_ = pnh.subscribe<std_msgs::Bool>("enable", 10, [this](const std_msgs::Bool::ConstPtr& m) { setEnabled(m->data); });
    enable_srv_ = pnh.advertiseService("set_enabled", &PolicyNode::onSetEnabled, this);
    timer_ = nh_.createTimer(ros::Duration(1.0 / rate), [this](const ros::TimerEvent&) { stream(); });
    setEnabled(p.flag("enabled", false));
    ROS_INFO("policy_node: %s (%d actions, input %dx%d), %.2f m/s, setpoints at %.0f Hz on %s (%s)%s%s, image timeout %.2f s%s",
             checkpoint.c_str(), actions_.size(), input_size_, input_size_, limits_.speed_mps, rate,
             cmd_pub_.getTopic().c_str(),
             local_frame_ ? ("local frame, heading from " + odom_sub_.getTopic()).c_str() : ("body frame " + frame_id_).c_str(),
             pose_pub_ ? " and " : "", pose_pub_ ? pose_pub_.getTopic().c_str() : "", timeout_s_,
             reward_ ? ", depth stop on" : "");
  }

 private:
  // The view the policy was trained on: its camera preset beside the checkpoint (export_policy
  // copies it as camera_NAME.yaml), else the package's config/camera/NAME.yaml.
  void loadTrainedCamera(std::string name, const std::string& checkpoint) {
    const fs::path dir = fs::path(checkpoint).parent_path();
    if (name.empty()) {
      try {
        name = trainedCamera(checkpoint);
      } catch (const std::runtime_error& e) {
        throw ParamError(e.what());
      }
    }
    if (name.empty()) {
      ROS_WARN("policy_node: the camera this policy was trained with is not known (no ~trained_camera, no training.yaml "
               "beside %s): images are flown whole, whatever their field of view", checkpoint.c_str());
      return;
    }
    fs::path preset = dir / ("camera_" + name + ".yaml");
    if (!fs::exists(preset)) preset = fs::path(ros::package::getPath("uav_dqn")) / "config" / "camera" / (name + ".yaml");
    if (!fs::exists(preset))
      throw ParamError("the policy's training camera '" + name + "' has no preset (" + preset.string() + ")");
    try {
      trained_ = sim::loadCameraPreset(preset.string()).camera;
    } catch (const std::exception& e) {
      throw ParamError(preset.string() + ": " + e.what());
    }
    have_trained_ = true;
    ROS_INFO("policy_node: trained with camera %s (%.1f deg, %dx%d, %s): wider images are cropped to that view",
             name.c_str(), trained_.hfov_rad * 180.0 / M_PI, trained_.width, trained_.height, preset.c_str());
  }

  // One camera stream's view: its camera_info's size and the crop of it the policy sees.
  struct StreamView {
    std::string name;
    bool known = false;      // a usable camera_info has arrived
    uint32_t width = 0, height = 0;
    boost::array<double, 9> K{};  // the intrinsics the crop was made from
    deploy::ImageCrop crop;
    std::string said;        // the last thing logged about it
    bool warned_no_info = false;
  };

  void say(StreamView& v, const std::string& what, bool warn) {
    if (v.said == what) return;
    v.said = what;
    if (warn) ROS_WARN("policy_node: %s", what.c_str());
    else ROS_INFO("policy_node: %s", what.c_str());
  }

  void onInfo(const sensor_msgs::CameraInfo& m, StreamView& v) {
    if (!have_trained_) return;
    // A camera publishes the same camera_info with every frame: its crop only when it changes.
    if (v.known && m.width == v.width && m.height == v.height && m.K == v.K) return;
    v.K = m.K;
    char text[400];
    try {
      v.crop = deploy::trainedView(static_cast<int>(m.width), static_cast<int>(m.height), m.K[0], m.K[4], m.K[2], m.K[5],
                                   trained_.hfov_rad, trained_.width, trained_.height);
    } catch (const std::exception& e) {
      v.known = false;
      std::snprintf(text, sizeof text, "%s's camera_info refused (%s): its images are flown whole", v.name.c_str(), e.what());
      say(v, text, true);
      return;
    }
    v.known = true, v.width = m.width, v.height = m.height;
    const double cam = v.crop.hfov_rad * 180.0 / M_PI, trained = trained_.hfov_rad * 180.0 / M_PI;
    if (v.crop.narrower)
      std::snprintf(text, sizeof text, "%s sees %.1f deg (camera_info, %ux%u): narrower than the %.1f deg this policy was "
                    "trained with; flown whole, it sees less than it learned from", v.name.c_str(), cam, m.width, m.height, trained);
    else if (v.crop.width == static_cast<int>(m.width) && v.crop.height == static_cast<int>(m.height))
      std::snprintf(text, sizeof text, "%s sees %.1f deg (camera_info, %ux%u), as trained: the whole image", v.name.c_str(), cam,
                    m.width, m.height);
    else
      std::snprintf(text, sizeof text, "%s sees %.1f deg (camera_info, %ux%u): cropped to %dx%d at (%d, %d), the %.1f deg "
                    "this policy was trained with", v.name.c_str(), cam, m.width, m.height, v.crop.width, v.crop.height,
                    v.crop.x, v.crop.y, trained);
    say(v, text, v.crop.narrower);
  }

  // The crop of an image of this size (its camera_info's), or the whole image.
  deploy::ImageCrop cropOf(StreamView& v, uint32_t width, uint32_t height) {
    if (have_trained_ && !v.known && !v.warned_no_info) {
      v.warned_no_info = true;
      ROS_WARN("policy_node: no camera_info on %s yet: its field of view is not checked (the whole image is flown)",
               image_transport::getCameraInfoTopic(v.name).c_str());
    }
    if (v.known && (width != v.width || height != v.height)) {
      say(v, v.name + ": the image's size differs from its camera_info's: the whole image is flown", true);
      v.known = false;
    }
    if (v.known) return v.crop;
    deploy::ImageCrop whole;
    whole.width = static_cast<int>(width), whole.height = static_cast<int>(height);
    return whole;
  }

  void setEnabled(bool on) {
    if (on && !enabled_) {  // a new flight: the LSTM from zeros, and no action until a new image
      state_h_ = learner::RecurrentState{};
      image_ok_ = false;
      have_target_ = false;
      bad_image_.clear();
    }
    enabled_ = on;
    stream();
  }

  bool onSetEnabled(std_srvs::SetBool::Request& req, std_srvs::SetBool::Response& res) {
    setEnabled(req.data);
    res.success = true;
    res.message = req.data ? "enabled" : "disabled";
    return true;
  }

  ros::Time stampOf(const std_msgs::Header& h) const { return h.stamp.isZero() ? ros::Time::now() : h.stamp; }

  // A camera image: the policy's step for rgb (and, with the newest depth image, for rgbd).
  void onImage(const sensor_msgs::ImageConstPtr& img) {
    last_image_ = stampOf(img->header);
    have_image_ = true;
    if (!enabled_) return stream();  // every image answered at once (the sim's sync_setpoints waits for it)
    try {
      const deploy::ImageCrop c = cropOf(image_view_, img->width, img->height);
      const size_t offset = static_cast<size_t>(c.y) * img->step +
                            static_cast<size_t>(c.x) * sensor_msgs::image_encodings::numChannels(img->encoding) *
                                (sensor_msgs::image_encodings::bitDepth(img->encoding) / 8);
      if (offset > img->data.size()) throw std::invalid_argument("the image's buffer is smaller than its size says");
      actor::toNetworkInput(img->encoding, img->data.data() + offset, img->data.size() - offset, c.width, c.height,
                            static_cast<int>(img->step), input_size_, rgb_);
      if (net_.input == "rgbd" && (depth_.empty() || std::abs((last_image_ - last_depth_).toSec()) > timeout_s_))
        throw std::invalid_argument("no depth image within image_timeout_s of it (the policy sees rgbd)");
      actor::networkInput(net_, {rgb_.data(), rgb_.size(), input_size_, input_size_, input_size_ * 3}, depthView(), pixels_);
      act();
    } catch (const std::exception& e) {
      refuse(e.what());
    }
  }

  void refuse(const std::string& why) {
    image_ok_ = false;
    if (bad_image_ != why) ROS_ERROR("policy_node: camera image refused: %s", why.c_str());
    bad_image_ = why;
    stream();  // the hover at once
  }

  actor::ImageView depthView() const {
    return {reinterpret_cast<const uint8_t*>(depth_.data()), depth_.size() * 4, depth_width_, depth_height_, depth_width_ * 4};
  }

  // The policy's step on pixels_ (the network's input): its action, and what it published.
  void act() {
    const learner::ActResult r = policy_->act(pixels_.data(), state_h_, 1.0, false);
    if (input_pub_.getNumSubscribers() > 0) {  // what the network sees: the camera's (rgb8), or its depth (mono8)
      sensor_msgs::Image in;
      in.header.stamp = last_image_;
      in.header.frame_id = "camera_optical_frame";
      in.width = in.height = static_cast<uint32_t>(input_size_);
      const bool depth = net_.input == "depth";
      in.encoding = depth ? "mono8" : "rgb8";
      in.step = in.width * (depth ? 1 : 3);
      if (!depth) {
        in.data = rgb_;
      } else {  // the depth channel (the first of depth_valid_channel's two)
        in.data.resize(in.step * in.height);
        for (size_t i = 0; i < in.data.size(); ++i) in.data[i] = pixels_[i * net_.channels()];
      }
      input_pub_.publish(in);
    }
    action_ = r.action;
    image_ok_ = true;
    if (pose_pub_ && odomFresh()) {  // the next step's pose from where the drone is now
      target_ = deploy::poseTargetFor(actions_, r.action, odom_position_, odom_yaw_);
      have_target_ = true;
    }
    bad_image_.clear();
    std_msgs::Int32 a;
    a.data = r.action;
    action_pub_.publish(a);
    std_msgs::Float32MultiArray q;
    q.data = r.q;
    q_pub_.publish(q);
    stream();  // the new action's setpoint at once, not at the timer's next tick (up to 1 / rate_hz later)
  }

  void onDepth(const sensor_msgs::ImageConstPtr& img) {
    int w = static_cast<int>(img->width), h = static_cast<int>(img->height);
    std::vector<float> depth;
    const std::string why = depthInMetres(*img, depth);  // 16UC1: 0 (no data) reads as NaN
    if (!why.empty()) {
      ROS_ERROR_THROTTLE(5.0, "policy_node: depth image refused: %s", why.c_str());
      depth_stop_ = true;  // no depth to trust: fail safe
      depth_.clear();
      if (net_.input == "depth") {
        last_image_ = stampOf(img->header);
        have_image_ = true;
        if (enabled_) refuse("a depth image refused: " + why);
        else stream();
      }
      return;
    }
    const deploy::ImageCrop c = cropOf(depth_view_, img->width, img->height);
    if (c.width != w || c.height != h) {  // the training camera's view of it
      std::vector<float> view(static_cast<size_t>(c.width) * c.height);
      for (int r = 0; r < c.height; ++r)
        std::copy_n(depth.begin() + static_cast<size_t>(c.y + r) * w + c.x, c.width, view.begin() + static_cast<size_t>(r) * c.width);
      depth.swap(view);
      w = c.width, h = c.height;
    }
    depth_stop_ = reward_->compute(depth.data(), w, h, w).crash;
    depth_.swap(depth);
    depth_width_ = w, depth_height_ = h;
    last_depth_ = stampOf(img->header);
    if (net_.input != "depth") return;
    last_image_ = last_depth_;  // the depth image is the policy's camera
    have_image_ = true;
    if (!enabled_) return stream();
    try {
      actor::networkInput(net_, {}, depthView(), pixels_);
      act();
    } catch (const std::exception& e) {
      refuse(e.what());
    }
  }

  void onOdom(const nav_msgs::Odometry::ConstPtr& m) {
    const auto& p = m->pose.pose;
    const Eigen::Quaterniond q(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z);
    if (!std::isfinite(p.position.x + p.position.y + p.position.z) || !(q.norm() > 0.5)) {
      ROS_ERROR_THROTTLE(5.0, "policy_node: odometry refused: a position that is not finite or an orientation that is not a unit quaternion");
      return;
    }
    odom_position_ = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
    odom_yaw_ = deploy::yawOf(q);
    odom_frame_ = m->header.frame_id;
    last_odom_ = stampOf(m->header);
    have_odom_ = true;
  }

  bool odomFresh() const { return have_odom_ && (ros::Time::now() - last_odom_).toSec() <= timeout_s_; }

  // The position setpoint: the next step's pose while flying on fresh odometry, else the pose it
  // held when it stopped flying (a hover in place). Nothing before the first odometry.
  void streamPosition(State s, const ros::Time& now) {
    const bool fresh = odomFresh();
    if (fresh != odom_fresh_logged_) {
      if (fresh) ROS_INFO("policy_node: odometry received: position setpoints in '%s'", odom_frame_.c_str());
      else ROS_WARN("policy_node: %s: position setpoints hold the last pose", have_odom_ ? "odometry older than image_timeout_s" : "no odometry yet");
      odom_fresh_logged_ = fresh;
    }
    if (!have_odom_) return;
    const bool fly = s == State::kFlying && have_target_ && fresh;
    if (!fly && !holding_) hold_ = {odom_position_, odom_yaw_};
    holding_ = !fly;
    const deploy::PoseTarget& t = fly ? target_ : hold_;
    geometry_msgs::PoseStamped ps;
    ps.header.stamp = now;
    ps.header.frame_id = odom_frame_;
    ps.pose.position.x = t.position.x(), ps.pose.position.y = t.position.y(), ps.pose.position.z = t.position.z();
    ps.pose.orientation.z = std::sin(t.yaw_rad / 2), ps.pose.orientation.w = std::cos(t.yaw_rad / 2);
    pose_pub_.publish(ps);
  }

  void stream() {
    State s = State::kFlying;
    const ros::Time now = ros::Time::now();
    const bool stale = (now - last_image_).toSec() > timeout_s_;
    if (!enabled_) s = State::kDisabled;
    else if (!have_image_ || stale) s = have_image_ ? State::kStale : State::kNoImage;
    else if (!image_ok_) s = bad_image_.empty() ? State::kNoImage : State::kBadImage;  // none taken since enabled
    else if (reward_ && depth_stop_) s = State::kDepthStop;
    else if (local_frame_ && !odomFresh()) s = State::kNoOdometry;
    if (s != state_) {
      if (s == State::kFlying || s == State::kDisabled) ROS_INFO("policy_node: %s", describe(s));
      else ROS_WARN("policy_node: %s", describe(s));
      state_ = s;
    }
    geometry_msgs::TwistStamped cmd;
    cmd.header.stamp = now;
    cmd.header.frame_id = local_frame_ ? odom_frame_ : frame_id_;
    deploy::Setpoint sp;
    if (s == State::kFlying) sp = deploy::setpointFor(actions_, action_, limits_);
    if (local_frame_) {
      const deploy::LocalSetpoint l = deploy::toLocal(sp, odom_yaw_);
      cmd.twist.linear.x = l.vx, cmd.twist.linear.y = l.vy, cmd.twist.linear.z = l.vz, cmd.twist.angular.z = l.yaw_rate;
    } else {
      cmd.twist.linear.x = sp.vx, cmd.twist.linear.z = sp.vz, cmd.twist.angular.z = sp.yaw_rate;
    }
    cmd_pub_.publish(cmd);
    if (pose_pub_) streamPosition(s, now);
    if (marker_pub_.getNumSubscribers() > 0) {  // the commanded direction, one second ahead
      visualization_msgs::Marker m;
      m.header = cmd.header;
      m.ns = "policy", m.type = visualization_msgs::Marker::ARROW, m.action = visualization_msgs::Marker::ADD;
      geometry_msgs::Point a, b;
      b.x = sp.vx * std::cos(sp.yaw_rate), b.y = sp.vx * std::sin(sp.yaw_rate), b.z = sp.vz;
      m.points = {a, b};
      m.scale.x = 0.05, m.scale.y = 0.1, m.scale.z = 0.1;
      m.color.g = s == State::kFlying ? 0.9f : 0.2f, m.color.r = s == State::kFlying ? 0.1f : 0.9f, m.color.a = 1.0f;
      m.pose.orientation.w = 1.0;
      marker_pub_.publish(m);
    }
  }

  ros::NodeHandle nh_;
  image_transport::ImageTransport it_;
  image_transport::Subscriber image_sub_, depth_sub_;
  ros::Publisher cmd_pub_, pose_pub_, action_pub_, q_pub_, marker_pub_, input_pub_;
  ros::Subscriber enable_sub_, odom_sub_, image_info_sub_, depth_info_sub_;
  sim::CameraModel trained_;  // the training camera (have_trained_)
  bool have_trained_ = false;
  StreamView image_view_, depth_view_;
  ros::ServiceServer enable_srv_;
  ros::Timer timer_;
  std::unique_ptr<learner::Policy> policy_;
  std::unique_ptr<reward::DepthReward> reward_;
  learner::RecurrentState state_h_;
  sim::ActionModel actions_;
  deploy::SetpointLimits limits_;
  learner::NetworkConfig net_;
  std::vector<uint8_t> rgb_, pixels_;  // the camera image at the input size; the network's input
  std::vector<float> depth_;  // the newest depth image (metres), depth_width_ x depth_height_
  int depth_width_ = 0, depth_height_ = 0;
  std::string frame_id_, bad_image_;
  int input_size_ = 0, action_ = -1;
  double timeout_s_ = 0.5;
  bool enabled_ = false, have_image_ = false, image_ok_ = false, depth_stop_ = false, local_frame_ = true;
  ros::Time last_image_, last_odom_, last_depth_;
  Eigen::Vector3d odom_position_ = Eigen::Vector3d::Zero();
  double odom_yaw_ = 0;
  std::string odom_frame_;
  deploy::PoseTarget target_, hold_;
  bool have_odom_ = false, have_target_ = false, holding_ = false, odom_fresh_logged_ = true;
  State state_ = State::kNoImage;
};

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "policy_node");
  ros::NodeHandle nh, pnh("~");
  try {
    PolicyNode node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("policy_node: %s", e.what());
    return 1;
  }
  return 0;
}
