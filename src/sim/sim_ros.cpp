#include "sim/sim_ros.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <geometry_msgs/TwistStamped.h>
#include <nav_msgs/Odometry.h>
#include <ros/package.h>
#include <rosgraph_msgs/Clock.h>
#include <sensor_msgs/image_encodings.h>
#include <visualization_msgs/MarkerArray.h>

#include "common/params.h"
#include "reward/reward_params.h"
#include "sim/markers.h"
#include "common/wall_throttle.h"
#include "uav_dqn/EpisodeWorld.h"
#include "uav_dqn/StepInfo.h"

namespace uav_dqn {
namespace {

geometry_msgs::Pose toPose(const Eigen::Isometry3d& T) {
  geometry_msgs::Pose p;
  p.position.x = T.translation().x(), p.position.y = T.translation().y(), p.position.z = T.translation().z();
  const Eigen::Quaterniond q(T.linear());
  p.orientation.x = q.x(), p.orientation.y = q.y(), p.orientation.z = q.z(), p.orientation.w = q.w();
  return p;
}

geometry_msgs::TransformStamped toTransform(const Eigen::Isometry3d& T, const std::string& parent,
                                            const std::string& child, const ros::Time& stamp) {
  geometry_msgs::TransformStamped t;
  t.header.stamp = stamp;
  t.header.frame_id = parent;
  t.child_frame_id = child;
  const geometry_msgs::Pose p = toPose(T);
  t.transform.translation.x = p.position.x, t.transform.translation.y = p.position.y;
  t.transform.translation.z = p.position.z;
  t.transform.rotation = p.orientation;
  return t;
}

sensor_msgs::CameraInfo cameraInfo(const sim::CameraModel& c, const std::string& frame) {
  sensor_msgs::CameraInfo info;
  info.header.frame_id = frame;
  info.width = c.width, info.height = c.height;
  info.distortion_model = "plumb_bob";
  info.D.assign(5, 0.0);
  info.K = {c.fx(), 0, c.cx(), 0, c.fy(), c.cy(), 0, 0, 1};
  info.R = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  info.P = {c.fx(), 0, c.cx(), 0, 0, c.fy(), c.cy(), 0, 0, 0, 1, 0};
  return info;
}

std::string prefixed(const std::string& ns, const std::string& frame) {
  std::string p = ns;
  while (!p.empty() && p.front() == '/') p.erase(p.begin());
  return p.empty() ? frame : p + "/" + frame;
}

}  // namespace

// The simulator's configuration from the node's parameters (sim.launch loads config/sim.yaml, the
// camera preset and config/reward.yaml there): camera, looks and their randomisation, the depth
// camera model, actions, body, starts, the world set's order; validated.
sim::SimConfig SimRos::readConfig(const Params& p, const ros::NodeHandle& pnh) {
  sim::SimConfig cfg;
  cfg.camera.width = p.integer("camera/width_px", cfg.camera.width, 1, sim::CameraModel::kMaxPixels);
  cfg.camera.height = p.integer("camera/height_px", cfg.camera.height, 1, sim::CameraModel::kMaxPixels);
  cfg.camera.hfov_rad = p.number("camera/hfov_deg", cfg.camera.hfov_rad * 180.0 / M_PI, 1.0, 179.0) * M_PI / 180.0;
  cfg.camera.max_range_m = p.number("camera/max_range_m", cfg.camera.max_range_m, 0.1, 1000.0);
  cfg.camera.supersample = p.integer("camera/supersample", cfg.camera.supersample, 1, 2);
  sim::Appearance& look = cfg.appearance;
  look.light_azimuth_deg = p.number("appearance/light_azimuth_deg", look.light_azimuth_deg, -360.0, 720.0);
  look.light_elevation_deg = p.number("appearance/light_elevation_deg", look.light_elevation_deg, -90.0, 90.0);
  look.light_intensity = p.number("appearance/light_intensity", look.light_intensity, 0.0, 4.0);
  look.ambient = p.number("appearance/ambient", look.ambient, 0.0, 4.0);
  look.exposure = p.number("appearance/exposure", look.exposure, 0.01, 16.0);
  look.gamma = p.number("appearance/gamma", look.gamma, 0.1, 10.0);
  look.noise_std = p.number("appearance/noise_std", look.noise_std, 0.0, 1.0);
  look.blur_sigma_px = p.number("appearance/blur_sigma_px", look.blur_sigma_px, 0.0, 20.0);
  sim::AppearanceRanges& dr = cfg.randomization;
  dr.enabled = p.flag("randomization/enabled", false);
  auto range = [&](const std::string& key, std::pair<double, double>& r, double fixed) {
    const std::vector<double> v = p.numbers("randomization/" + key, {fixed, fixed});
    if (v.size() != 2 || !(v[0] <= v[1]))
      throw ParamError("parameter " + p.fullName("randomization/" + key) + " must be [lo, hi] with lo <= hi");
    r = {v[0], v[1]};
  };
  range("material_gain", dr.material_gain, 1.0);
  range("light_azimuth_deg", dr.light_azimuth_deg, look.light_azimuth_deg);
  range("light_elevation_deg", dr.light_elevation_deg, look.light_elevation_deg);
  range("light_intensity", dr.light_intensity, look.light_intensity);
  range("ambient", dr.ambient, look.ambient);
  range("exposure", dr.exposure, look.exposure);
  range("gamma", dr.gamma, look.gamma);
  range("noise_std", dr.noise_std, look.noise_std);
  range("blur_sigma_px", dr.blur_sigma_px, look.blur_sigma_px);
  sim::DepthSensorConfig& ds = cfg.depth_sensor;
  ds.enabled = p.flag("depth_sensor/enabled", ds.enabled);
  ds.min_range_m = p.number("depth_sensor/min_range_m", ds.min_range_m, 0.0, 100.0);
  ds.max_range_m = p.number("depth_sensor/max_range_m", ds.max_range_m, 0.01, 65.0);
  ds.noise_per_m2 = p.number("depth_sensor/noise_per_m2", ds.noise_per_m2, 0.0, 1.0);
  ds.edge_jump = p.number("depth_sensor/edge_jump", ds.edge_jump, 1e-6, 10.0);
  ds.edge_dropout = p.number("depth_sensor/edge_dropout", ds.edge_dropout, 0.0, 1.0);
  ds.surface_dropout = p.number("depth_sensor/surface_dropout", ds.surface_dropout, 0.0, 1.0);
  ds.surface_patch_m = p.number("depth_sensor/surface_patch_m", ds.surface_patch_m, 1e-3, 100.0);
  sim::DepthSensorRanges& dsr = cfg.depth_sensor_ranges;
  // Drawn per episode in training (sim.launch's randomize_sensor), the nominal model otherwise.
  dsr.enabled = ds.enabled && p.flag("depth_sensor/randomize", false);
  auto sensor_range = [&](const std::string& key, std::pair<double, double>& r, double nominal) {
    const std::vector<double> v = p.numbers("depth_sensor/ranges/" + key, {nominal, nominal});
    if (v.size() != 2 || !(v[0] <= v[1]))
      throw ParamError("parameter " + p.fullName("depth_sensor/ranges/" + key) + " must be [lo, hi] with lo <= hi");
    r = {v[0], v[1]};
  };
  sensor_range("noise_per_m2", dsr.noise_per_m2, ds.noise_per_m2);
  sensor_range("edge_dropout", dsr.edge_dropout, ds.edge_dropout);
  sensor_range("surface_dropout", dsr.surface_dropout, ds.surface_dropout);
  cfg.actions.climb_deg = p.numbers("actions/climb_angles_deg", cfg.actions.climb_deg);
  cfg.actions.yaw_deg = p.numbers("actions/yaw_angles_deg", cfg.actions.yaw_deg);
  cfg.actions.step_m = p.number("actions/step_length_m", cfg.actions.step_m, 0.001, 10.0);
  auto degrees = [](const std::vector<double>& v) {
    std::string s;
    char one[32];
    for (double d : v) std::snprintf(one, sizeof(one), "%s%.1f", s.empty() ? "" : ", ", d), s += one;
    return "[" + s + "]";
  };
  ROS_INFO("sim: action grid '%s': climb %s x yaw %s deg, steps of %.2f m", p.text("actions/name", "").c_str(),
           degrees(cfg.actions.climb_deg).c_str(), degrees(cfg.actions.yaw_deg).c_str(), cfg.actions.step_m);
  cfg.body_radius_m = p.number("body_radius_m", cfg.body_radius_m, 0.01, 5.0);
  cfg.step_duration_s = p.number("step_duration_s", cfg.step_duration_s, 0.001, 10.0);
  cfg.seed = static_cast<uint64_t>(p.integer("seed", 0, 0, std::numeric_limits<int>::max()));
  cfg.start_jitter_m = p.number("start_jitter_m", 0.0, 0.0, 100.0);
  cfg.start_jitter_yaw_deg = p.number("start_jitter_yaw_deg", 0.0, 0.0, 180.0);
  cfg.start_min_view_m = p.number("start_min_view_m", cfg.start_min_view_m, 0.0, 20.0);
  cfg.reward = readRewardConfig(Params(ros::NodeHandle(pnh, "reward")));  // sim.launch loads config/reward.yaml there
  ROS_INFO("sim: start check with the reward's window %.2f x %.2f, thresh %.2f m, lambda %.3f, crash below %.4f",
           cfg.reward.window_width_fraction, cfg.reward.window_height_fraction, cfg.reward.thresh_m,
           cfg.reward.trim_fraction, cfg.reward.crash_threshold);
  const std::vector<double> offset = p.numbers("camera_offset_m", {0.1, 0.0, 0.0});
  if (offset.size() != 3) throw ParamError("parameter " + p.fullName("camera_offset_m") + " must be [x, y, z]");
  cfg.camera_offset_m = Eigen::Vector3d(offset[0], offset[1], offset[2]);
  cfg.world_block_episodes = p.integer("world_block_episodes", cfg.world_block_episodes, 1, 1000000);
  cfg.world_cache = p.integer("world_cache", cfg.world_cache, 1, 64);
  const std::string order = p.text("world_order", "random");
  if (order != "random" && order != "cycle")
    throw ParamError("parameter " + p.fullName("world_order") + " must be random or cycle, got '" + order + "'");
  cfg.world_cycle = order == "cycle";
  cfg.validate();
  return cfg;
}

// The frames and how time is kept: world_frame, markers, clock, the agent's frame names.
void SimRos::readFrames(const Params& p, const ros::NodeHandle& nh) {
  world_frame_ = p.text("world_frame", "map");
  if (world_frame_.empty() || world_frame_.find_first_of(" \t") != std::string::npos)
    throw ParamError("parameter " + p.fullName("world_frame") + " must be a frame name, got '" + world_frame_ + "'");
  markers_ = p.text("markers", "faces");
  // What world/markers may latch to every rviz; a larger world is drawn coarser (sim/markers.h).
  markers_max_mb_ = p.number("markers_max_mb", 8.0, 0.1, 1000.0);
  if (markers_ != "faces" && markers_ != "voxels")
    throw ParamError("parameter " + p.fullName("markers") + " must be faces or voxels, got '" + markers_ + "'");
  const std::string clock = p.text("clock", "sim");
  if (clock != "sim" && clock != "wall")
    throw ParamError("parameter " + p.fullName("clock") + " must be sim or wall, got '" + clock + "'");
  // sim: lock-step sim time, published on /clock (one sim per ROS graph: reproducible runs);
  // wall: every message stamped from the wall clock (several sims share one time base, as tf, rviz
  // and rosbag see it; /use_sim_time must then be false).
  wall_clock_ = clock == "wall";
  publish_clock_ = !wall_clock_;
  if (wall_clock_ && ros::Time::isSimTime())
    throw ParamError("parameter " + p.fullName("clock") + " is wall, but /use_sim_time is true: set it false");
  const std::string ns = p.text("frame_prefix", nh.getNamespace());
  base_frame_ = prefixed(ns, "base_link");
  camera_frame_ = prefixed(ns, "camera_link");
  optical_frame_ = prefixed(ns, "camera_optical_frame");
  odom_frame_ = prefixed(ns, "odom");
}

// The world (or set of worlds) built, said and, when asked, saved as an octree.
void SimRos::buildWorld(const Params& p, const sim::SimConfig& cfg) {
  const std::string world = p.text("world", "long_corridor");
  const std::string worlds_dir = p.text("worlds_dir", ros::package::getPath("uav_dqn") + "/config/worlds");
  const ros::WallTime t0 = ros::WallTime::now();
  // A scan's unknown space: occupied (default: not a start, not free to fly, seen as a surface) or free.
  const std::string unknown = p.text("unknown_space", "occupied");
  if (unknown != "occupied" && unknown != "free")
    throw ParamError("parameter " + p.fullName("unknown_space") + " must be occupied or free, got '" + unknown + "'");
  const sim::UnknownSpace unknown_space = unknown == "free" ? sim::UnknownSpace::kFree : sim::UnknownSpace::kOccupied;
  const sim::WorldSet worlds(world);
  sim_ = std::make_unique<sim::Simulator>(
      worlds, [worlds_dir, unknown_space](const std::string& arg) { return sim::loadWorld(arg, worlds_dir, unknown_space); },
      cfg);
  if (!worlds.single())
    ROS_INFO("sim: a set of %llu worlds (%s), in blocks of %d episodes (%s order), %d built worlds kept",
             static_cast<unsigned long long>(worlds.size()), world.c_str(), cfg.world_block_episodes, cfg.world_cycle ? "cycle" : "random",
             cfg.world_cache);
  world_changes_ = sim_->worldChanges();
  ROS_INFO("sim: world '%s' (%s): %zu face rectangles, %zu start poses, bounds [%.1f %.1f %.1f]..[%.1f %.1f %.1f] m, "
           "camera %dx%d, %d actions, appearance %s; built in %.2f s",
           sim_->world().name.c_str(), sim_->worldArg().c_str(), sim_->mesh().rects.size(), sim_->starts().size(),
           sim_->world().bounds.min().x(), sim_->world().bounds.min().y(), sim_->world().bounds.min().z(),
           sim_->world().bounds.max().x(), sim_->world().bounds.max().y(), sim_->world().bounds.max().z(),
           cfg.camera.width, cfg.camera.height, cfg.actions.size(),
           cfg.randomization.enabled ? "randomised per episode" : "fixed", (ros::WallTime::now() - t0).toSec());
  const std::string save = p.text("save_octomap", "");
  if (!save.empty()) {
    try {
      sim::saveOctree(*sim_->world().tree, save);
      ROS_INFO("sim: world saved as %s", save.c_str());
    } catch (const sim::WorldError& e) {
      ROS_ERROR("sim: save_octomap: %s; the simulation runs on without it", e.what());
    }
  }

}

// Camera, depth, ground truth, odometry, step info, markers, episode world and the clock.
void SimRos::advertise(const sim::SimConfig& cfg) {
  camera_info_ = cameraInfo(cfg.camera, optical_frame_);
  rgb_pub_ = it_.advertiseCamera("camera/rgb/image_raw", 2);
  depth_pub_ = it_.advertiseCamera("camera/depth/image_raw", 2);
  truth_pub_ = it_.advertiseCamera("ground_truth/depth/image_raw", 2);
  if (cfg.depth_sensor.enabled)
    ROS_INFO("sim: depth camera model on: camera/depth/image_raw is 16UC1 millimetres (0 = no data), %.2f-%.1f m, "
             "noise %.4f m x z^2, edge dropout %.2f, surface dropout %.2f (%s); ground_truth/depth/image_raw is the true "
             "depth (the reward's)",
             cfg.depth_sensor.min_range_m, cfg.depth_sensor.max_range_m, cfg.depth_sensor.noise_per_m2,
             cfg.depth_sensor.edge_dropout, cfg.depth_sensor.surface_dropout,
             cfg.depth_sensor_ranges.enabled ? "drawn per episode" : "fixed");
  odom_pub_ = nh_.advertise<nav_msgs::Odometry>("odom", 10);
  step_pub_ = nh_.advertise<StepInfo>("step_info", 10);
  marker_pub_ = nh_.advertise<visualization_msgs::MarkerArray>("world/markers", 1, true);
  // A queue, not 1: every episode's world must reach flight_report, also on a loaded machine.
  episode_world_pub_ = nh_.advertise<EpisodeWorld>("episode_world", 100, true);
  if (publish_clock_) clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
}

// How the drone moves: lock-step actions, or continuous velocity setpoints with its dynamics.
void SimRos::setUpMotion(const Params& p) {
  // lockstep (training, evaluation): an Action moves the drone one step; continuous: it follows
  // velocity setpoints (cmd_vel, geometry_msgs/TwistStamped in the body frame) with a first-order
  // response, the camera at camera_rate_hz of sim time (deploy.launch's closed loop).
  const std::string mode = p.text("mode", "lockstep");
  if (mode != "lockstep" && mode != "continuous")
    throw ParamError("parameter " + p.fullName("mode") + " must be lockstep or continuous, got '" + mode + "'");
  continuous_ = mode == "continuous";
  if (continuous_) {
    if (wall_clock_) throw ParamError("parameter " + p.fullName("mode") + " continuous runs on sim time: clock must be sim");
    physics_dt_s_ = 1.0 / p.number("physics_rate_hz", 100.0, 10.0, 10000.0);
    frame_period_s_ = 1.0 / p.number("camera_rate_hz", 15.0, 0.5, 1000.0);
    const double factor = p.number("real_time_factor", 1.0, 0.01, 1000.0);
    sim::VehicleConfig vehicle;
    vehicle.time_constant_s = p.number("velocity_time_constant_s", vehicle.time_constant_s, 0.001, 10.0);
    vehicle.max_acceleration_mps2 = p.number("max_acceleration_mps2", vehicle.max_acceleration_mps2, 0.01, 100.0);
    vehicle.setpoint_timeout_s = p.number("setpoint_timeout_s", vehicle.setpoint_timeout_s, 0.01, 60.0);
    camera_latency_s_ = p.number("camera_latency_s", 0.0, 0.0, 1.0);
    sync_setpoints_ = p.flag("sync_setpoints", false);
    sync_timeout_s_ = p.number("sync_timeout_s", 0.5, 0.001, 60.0);
    // How cmd_vel's twist is read, as MAVROS's setpoint_velocity reads it: local (its default: the
    // linear velocity in the local frame, odom/map axes) or body (mav_frame BODY_NED: base_link).
    const std::string cmd_frame = p.text("cmd_frame", "local");
    if (cmd_frame != "local" && cmd_frame != "body")
      throw ParamError("parameter " + p.fullName("cmd_frame") + " must be local or body, got '" + cmd_frame + "'");
    vehicle.local_frame = cmd_frame == "local";
    vehicle_ = std::make_unique<sim::Vehicle>(vehicle);
    cmd_sub_ = nh_.subscribe<geometry_msgs::TwistStamped>("cmd_vel", 10, [this](const geometry_msgs::TwistStamped::ConstPtr& c) {
      if (!vehicle_->setpoint({c->twist.linear.x, c->twist.linear.y, c->twist.linear.z, c->twist.angular.z}, sim_->simTime()))
        ROS_ERROR_WALL_THROTTLE(1.0, "sim: a setpoint that is not finite: hovering instead");
      awaiting_setpoint_ = false;
    });
    physics_timer_ = nh_.createWallTimer(ros::WallDuration(physics_dt_s_ / factor), [this](const ros::WallTimerEvent&) {
      physicsTick();
    });
    start_draw_ = p.integer("start_draw", 0, 0, std::numeric_limits<int>::max());
    ROS_INFO("sim: continuous mode: physics at %.0f Hz, camera at %.1f Hz of sim time, %.2fx real time, time constant "
             "%.2f s, acceleration up to %.1f m/s^2, hover %.2f s after the last setpoint; cmd_vel read in the %s frame; "
             "camera latency %.0f ms%s",
             1.0 / physics_dt_s_, 1.0 / frame_period_s_, factor, vehicle.time_constant_s, vehicle.max_acceleration_mps2,
             vehicle.setpoint_timeout_s, vehicle.local_frame ? "local (MAVROS's default)" : "body", 1e3 * camera_latency_s_,
             sync_setpoints_ ? "; the clock waits for a setpoint after each frame (sync_setpoints)" : "");
  } else {
    action_sub_ = nh_.subscribe("action", 10, &SimRos::onAction, this, ros::TransportHints().tcpNoDelay());
  }
}

SimRos::SimRos(ros::NodeHandle nh, ros::NodeHandle pnh) : nh_(nh), it_(nh) {
  const Params p(pnh);
  const sim::SimConfig cfg = readConfig(p, pnh);
  readFrames(p, nh);
  buildWorld(p, cfg);
  advertise(cfg);
  setUpMotion(p);
  reset_srv_ = nh_.advertiseService("reset", &SimRos::onReset, this);

  // The world's markers leave out the top layer (the ceiling) so that rviz sees the drone inside.
  markers_max_z_set_ = pnh.hasParam("markers_max_z_m");
  markers_max_z_m_ = p.number("markers_max_z_m", sim_->world().bounds.max().z() - 0.35, -1e4, 1e4);
  publishStatic();
  publishMarkers();
  // Lock-step time stands still between steps; it is republished at 10 Hz of wall time (as a
  // paused Gazebo does) so that nodes that wait for a valid time (rosbag record) can start.
  if (publish_clock_)
    clock_timer_ = nh_.createWallTimer(ros::WallDuration(0.1), [this](const ros::WallTimerEvent&) {
      rosgraph_msgs::Clock clock;
      clock.clock = ros::Time(sim_->simTime());
      clock_pub_.publish(clock);
    });
  if (continuous_) {  // a flight starts at once, at the start of draw start_draw (as a drawn reset)
    ResetEpisode::Request req;
    ResetEpisode::Response res;
    req.start_index = ResetEpisode::Request::DRAWN_START;
    req.draw = static_cast<uint32_t>(start_draw_);
    onReset(req, res);
    if (!res.success) throw std::invalid_argument("continuous mode: the first reset failed: " + res.message);
  }
}

void SimRos::publishStatic() {
  Eigen::Isometry3d link = Eigen::Isometry3d::Identity();
  link.translation() = sim_->config().camera_offset_m;
  const ros::Time stamp = stamp_ = nextStamp();
  // REP 105: map -> odom is static in simulation (odometry does not drift), odom -> base_link moves.
  static_tf_.sendTransform({toTransform(Eigen::Isometry3d::Identity(), world_frame_, odom_frame_, stamp),
                            toTransform(link, base_frame_, camera_frame_, stamp),
                            toTransform(sim::Simulator::opticalInCameraLink(), camera_frame_, optical_frame_, stamp)});
  // The drone's initial pose, so that rviz shows it before the first episode.
  tf_.sendTransform(toTransform(sim_->basePose(), odom_frame_, base_frame_, stamp));
}

void SimRos::publishMarkers() {
  visualization_msgs::MarkerArray array;
  std::string note;
  visualization_msgs::Marker world =
      sim::worldMarker(*sim_, markers_ == "faces", markers_max_z_m_, static_cast<size_t>(markers_max_mb_ * 1e6), &note);
  world.header.frame_id = world_frame_;
  world.header.stamp = stamp_;
  if (!note.empty()) ROS_WARN("sim: world markers: %s", note.c_str());
  array.markers.push_back(world);

  visualization_msgs::Marker bounds = world;
  bounds.ns = "bounds";
  bounds.type = visualization_msgs::Marker::LINE_LIST;
  bounds.points.clear();
  bounds.colors.clear();
  bounds.scale.x = 0.03;
  bounds.scale.y = bounds.scale.z = 0.0;
  bounds.color.r = 1.0, bounds.color.g = 0.6, bounds.color.a = 1.0;
  const Eigen::AlignedBox3d& b = sim_->world().bounds;
  for (int a = 0; a < 3; ++a)
    for (int corner = 0; corner < 8; ++corner) {
      if (corner & (1 << a)) continue;
      Eigen::Vector3d p0, p1;
      for (int k = 0; k < 3; ++k) p0[k] = (corner & (1 << k)) ? b.max()[k] : b.min()[k];
      p1 = p0;
      p1[a] = b.max()[a];
      geometry_msgs::Point q0, q1;
      q0.x = p0.x(), q0.y = p0.y(), q0.z = p0.z(), q1.x = p1.x(), q1.y = p1.y(), q1.z = p1.z();
      bounds.points.push_back(q0);
      bounds.points.push_back(q1);
    }
  array.markers.push_back(bounds);

  for (size_t i = 0; i < sim_->starts().size(); ++i) {
    visualization_msgs::Marker arrow = bounds;
    arrow.ns = "starts";
    arrow.id = static_cast<int>(i);
    arrow.type = visualization_msgs::Marker::ARROW;
    arrow.points.clear();
    arrow.scale.x = 0.8, arrow.scale.y = 0.12, arrow.scale.z = 0.12;
    arrow.color.r = 0.1, arrow.color.g = 0.9, arrow.color.b = 0.2, arrow.color.a = 1.0;
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = sim_->starts()[i].position;
    T.linear() = Eigen::AngleAxisd(sim_->starts()[i].yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    arrow.pose = toPose(T);
    array.markers.push_back(arrow);
  }
  ROS_INFO("sim: world markers (%s): %zu points, %.1f KB latched", markers_.c_str(), world.points.size(),
           ros::serialization::serializationLength(array) / 1024.0);
  marker_pub_.publish(array);
}

ros::Time SimRos::nextStamp() {
  if (!wall_clock_) return ros::Time(sim_->simTime());
  const ros::WallTime w = ros::WallTime::now();
  ros::Time t(w.sec, w.nsec);
  if (t <= stamp_) t = stamp_ + ros::Duration(0, 1000);  // strictly increasing: one stamp, one observation
  return t;
}

void SimRos::refuse(const Action& action, uint8_t status, const std::string& why) {
  StepInfo info;
  info.header.stamp = stamp_;  // the current observation's
  info.header.frame_id = world_frame_;
  info.episode = action.episode;
  info.step = action.step;
  info.action = static_cast<int32_t>(action.index);
  info.status = status;
  info.message = why;
  info.distance_m = sim_->state().distance_m;
  info.pose = toPose(sim_->basePose());
  step_pub_.publish(info);
}

void SimRos::onAction(const Action::ConstPtr& msg) {
  const sim::DroneState& s = sim_->state();
  if (s.episode == 0) {
    const std::string why = "no episode yet: call " + reset_srv_.getService() + " first";
    ROS_ERROR_WALL_THROTTLE(1.0, "sim: action refused: %s", why.c_str());
    return refuse(*msg, StepInfo::NO_EPISODE, why);
  }
  if (msg->episode != s.episode || msg->step != s.step) {
    const std::string why = "stale: for episode " + std::to_string(msg->episode) + " step " +
                            std::to_string(msg->step) + ", the sim is at episode " + std::to_string(s.episode) +
                            " step " + std::to_string(s.step);
    ROS_WARN_WALL_THROTTLE(1.0, "sim: action ignored: %s", why.c_str());
    return refuse(*msg, StepInfo::STALE, why);
  }
  const int n = sim_->config().actions.size();
  if (msg->index >= n) {
    const std::string why = "index " + std::to_string(msg->index) + " is out of range [0, " + std::to_string(n) +
                            "); the drone does not move";
    ROS_ERROR("sim: action refused: %s", why.c_str());
    return refuse(*msg, StepInfo::OUT_OF_RANGE, why);
  }
  const Eigen::Vector3d before = s.position;
  const double yaw_before = s.yaw_rad;
  sim_->step(msg->index);
  last_displacement_ = sim_->state().position - before;
  last_yaw_change_ = std::remainder(sim_->state().yaw_rad - yaw_before, 2.0 * M_PI);
  publishObservation();
}

bool SimRos::onReset(ResetEpisode::Request& req, ResetEpisode::Response& res) {
  try {
    if (req.use_pose) {
      Eigen::Quaterniond q(req.pose.orientation.w, req.pose.orientation.x, req.pose.orientation.y,
                           req.pose.orientation.z);
      if (!q.coeffs().allFinite() || q.norm() < 1e-6)
        throw std::invalid_argument("reset pose orientation is a zero or non-finite quaternion");
      q.normalize();
      const double yaw = std::atan2(2.0 * (q.w() * q.z() + q.x() * q.y()), 1.0 - 2.0 * (q.y() * q.y() + q.z() * q.z()));
      sim_->resetTo({Eigen::Vector3d(req.pose.position.x, req.pose.position.y, req.pose.position.z), yaw});
    } else if (req.start_index == ResetEpisode::Request::DRAWN_START) {
      sim_->resetDrawn(req.draw);
    } else {
      if (req.start_index < ResetEpisode::Request::RANDOM_START)
        throw std::out_of_range("start_index " + std::to_string(req.start_index) +
                                " is negative (use RANDOM_START = -1 or DRAWN_START = -2)");
      sim_->reset(req.start_index);
    }
  } catch (const std::exception& e) {
    res.success = false;
    res.message = e.what();
    ROS_ERROR("sim: reset refused: %s", e.what());
    return true;
  }
  afterWorldChange();
  if (vehicle_) vehicle_->stop();
  delayed_.clear();  // what the camera took before the reset never arrives
  awaiting_setpoint_ = false;  // nor is a setpoint owed for it
  frame_ = 0;
  next_frame_s_ = sim_->simTime() + frame_period_s_;
  collided_since_frame_ = out_of_bounds_since_frame_ = false;
  last_displacement_.setZero();
  last_yaw_change_ = 0.0;
  res.success = true;
  res.episode = sim_->state().episode;
  publishObservation();
  res.header.stamp = stamp_;  // the first observation's
  res.header.frame_id = world_frame_;
  res.pose = toPose(sim_->basePose());
  res.reach_m = sim_->reach();
  res.world = sim_->worldArg();
  EpisodeWorld where;
  where.header = res.header;
  where.episode = res.episode;
  where.world = res.world;
  where.name = sim_->world().name;
  where.reach_m = res.reach_m;
  episode_world_pub_.publish(where);
  res.message = "episode " + std::to_string(res.episode) + " started";
  return true;
}

// Continuous mode: one physics step of sim time (the vehicle's, sim/vehicle.h: the newest setpoint
// followed, swept as a lock-step is). The camera's frames go out every frame_period_s_ of sim time.
void SimRos::physicsTick() {
  if (sim_->state().episode == 0) return;  // nothing moves before the first reset
  if (awaiting_setpoint_) {  // sync_setpoints: the clock stands still until the frame's setpoint
    if ((ros::WallTime::now() - awaiting_since_).toSec() < sync_timeout_s_) return;
    awaiting_setpoint_ = false;
    ++sync_timeouts_;
    ROS_WARN_THROTTLE(10.0, "sim: no setpoint within sync_timeout_s (%.2f s of wall time) after a camera frame: the clock "
                      "goes on (%llu times so far)", sync_timeout_s_, static_cast<unsigned long long>(sync_timeouts_));
  }
  const Eigen::Vector3d before = sim_->state().position;
  vehicle_->step(*sim_, physics_dt_s_);
  collided_since_frame_ |= sim_->state().collision;
  out_of_bounds_since_frame_ |= sim_->state().out_of_bounds;
  last_displacement_ = sim_->state().position - before;
  if (sim_->simTime() + 1e-9 >= next_frame_s_) {
    ++frame_;
    next_frame_s_ += frame_period_s_;
    publishObservation();  // the clock first, then the frames
  } else if (publish_clock_) {
    rosgraph_msgs::Clock clock;
    clock.clock = ros::Time(sim_->simTime());
    clock_pub_.publish(clock);
  }
  publishDelayed();  // after the clock: a delayed frame arrives at its due time
}

void SimRos::publishDelayed() {
  while (!delayed_.empty() && delayed_.front().due_s <= sim_->simTime() + 1e-9) {
    const DelayedFrame& f = delayed_.front();
    deliver(f.depth, f.rgb, f.info);
    delayed_.pop_front();
  }
}

// A camera frame leaves; with sync_setpoints the clock then waits for the setpoint it causes.
void SimRos::deliver(const sensor_msgs::ImagePtr& depth, const sensor_msgs::ImagePtr& rgb, const sensor_msgs::CameraInfo& info) {
  if (depth) depth_pub_.publish(*depth, info);
  if (rgb) rgb_pub_.publish(*rgb, info);
  if (sync_setpoints_ && (depth || rgb)) {
    awaiting_setpoint_ = true;
    awaiting_since_ = ros::WallTime::now();
  }
}

// A set of worlds: a reset may have moved the drone into another world. rviz gets its markers,
// the log the worlds the set refused.
void SimRos::afterWorldChange() {
  for (; skipped_logged_ < sim_->skippedWorlds().size(); ++skipped_logged_)
    ROS_WARN("sim: world %s refused, another of the set flies instead: %s",
             sim_->skippedWorlds()[skipped_logged_].first.c_str(), sim_->skippedWorlds()[skipped_logged_].second.c_str());
  if (sim_->worldChanges() == world_changes_) return;
  world_changes_ = sim_->worldChanges();
  ROS_DEBUG("sim: episode %u flies in world %s", sim_->state().episode, sim_->worldArg().c_str());
  markers_max_z_m_ = markers_max_z_set_ ? markers_max_z_m_ : sim_->world().bounds.max().z() - 0.35;
  publishMarkers();
}

void SimRos::publishObservation() {
  const sim::DroneState& s = sim_->state();
  const ros::Time stamp = stamp_ = nextStamp();
  const Eigen::Isometry3d base = sim_->basePose();

  if (publish_clock_) {
    rosgraph_msgs::Clock clock;
    clock.clock = stamp;
    clock_pub_.publish(clock);
  }
  tf_.sendTransform(toTransform(base, odom_frame_, base_frame_, stamp));

  StepInfo info;
  info.header.stamp = stamp;
  info.header.frame_id = world_frame_;
  info.episode = s.episode;
  info.step = continuous_ ? frame_ : s.step;
  info.action = s.step == 0 || continuous_ ? -1 : s.last_action;
  info.collision = continuous_ ? collided_since_frame_ : s.collision;
  info.out_of_bounds = continuous_ ? out_of_bounds_since_frame_ : s.out_of_bounds;
  collided_since_frame_ = out_of_bounds_since_frame_ = false;
  info.distance_m = s.distance_m;
  info.pose = toPose(base);
  step_pub_.publish(info);

  const bool sensor = sim_->config().depth_sensor.enabled;
  const bool want_camera_depth = depth_pub_.getNumSubscribers() > 0, want_rgb = rgb_pub_.getNumSubscribers() > 0;
  const bool want_truth = truth_pub_.getNumSubscribers() > 0 || (want_camera_depth && !sensor);
  if (want_camera_depth || want_truth || want_rgb) {
    const sim::CameraModel& cam = sim_->config().camera;
    auto image = [&](const std::string& encoding, int bytes_per_pixel) {
      sensor_msgs::ImagePtr m = boost::make_shared<sensor_msgs::Image>();
      m->encoding = encoding;
      m->width = cam.width, m->height = cam.height, m->step = cam.width * bytes_per_pixel;
      m->data.resize(static_cast<size_t>(m->step) * cam.height);
      m->header.stamp = stamp, m->header.frame_id = optical_frame_, m->header.seq = info.step;
      return m;
    };
    sensor_msgs::ImagePtr truth, sensed, rgb;
    if (want_truth) truth = image(sensor_msgs::image_encodings::TYPE_32FC1, 4);
    if (want_camera_depth && sensor) sensed = image(sensor_msgs::image_encodings::TYPE_16UC1, 2);
    if (want_rgb) rgb = image(sensor_msgs::image_encodings::RGB8, 3);
    float* truth_px = truth ? reinterpret_cast<float*>(truth->data.data()) : nullptr;
    uint8_t* rgb_px = rgb ? rgb->data.data() : nullptr;
    if (sensed)
      sim_->renderSensor(reinterpret_cast<uint16_t*>(sensed->data.data()), truth_px, rgb_px);
    else
      sim_->render(truth_px, rgb_px);
    // The depth images first: the reward node answers while the RGB image travels.
    camera_info_.header.stamp = stamp;
    if (truth && truth_pub_.getNumSubscribers() > 0) truth_pub_.publish(*truth, camera_info_);
    sensor_msgs::ImagePtr depth = want_camera_depth ? (sensed ? sensed : truth) : nullptr;
    if (continuous_ && camera_latency_s_ > 0.0) {
      delayed_.push_back({sim_->simTime() + camera_latency_s_, depth, rgb, camera_info_});
      publishDelayed();
    } else {
      deliver(depth, rgb, camera_info_);
    }
  }

  nav_msgs::Odometry odom;
  odom.header.stamp = stamp;
  odom.header.frame_id = odom_frame_;  // REP 105; identical to the world frame in simulation
  odom.child_frame_id = base_frame_;
  odom.pose.pose = info.pose;
  // Exact in simulation, but zeros would read as "unknown": a tiny variance on the diagonal
  // (1 mm, 0.06 degrees standard deviation).
  for (int i = 0; i < 6; ++i) odom.pose.covariance[i * 7] = odom.twist.covariance[i * 7] = 1e-6;
  const Eigen::Vector3d v = continuous_ ? Eigen::Vector3d(vehicle_->velocity().head<3>())
                                        : base.linear().transpose() * last_displacement_ / sim_->config().step_duration_s;
  odom.twist.twist.linear.x = v.x(), odom.twist.twist.linear.y = v.y(), odom.twist.twist.linear.z = v.z();
  odom.twist.twist.angular.z = continuous_ ? vehicle_->velocity()[3] : last_yaw_change_ / sim_->config().step_duration_s;
  odom_pub_.publish(odom);
}

}  // namespace uav_dqn
