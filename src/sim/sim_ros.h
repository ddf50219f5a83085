// ROS wrapper of the simulator: parameters in, topics, tf and the reset service out (docs/design.md's
// topic contract). Lock-step: an Action for the current observation moves the drone, then the next
// observation is rendered and published; sim time advances by a fixed step and goes out on /clock.
#pragma once

#include <deque>
#include <memory>
#include <string>

#include <image_transport/image_transport.h>
#include <ros/ros.h>
#include <sensor_msgs/CameraInfo.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include "common/params.h"
#include "sim/simulator.h"
#include "sim/vehicle.h"
#include "uav_dqn/Action.h"
#include "uav_dqn/ResetEpisode.h"

namespace uav_dqn {

class SimRos {
 public:
  // Throws ParamError / sim::WorldError / std::invalid_argument when the configuration is wrong.
  SimRos(ros::NodeHandle nh, ros::NodeHandle pnh);

 private:
  // The constructor's parts, in its order.
  static sim::SimConfig readConfig(const Params& p, const ros::NodeHandle& pnh);
  void readFrames(const Params& p, const ros::NodeHandle& nh);
  void buildWorld(const Params& p, const sim::SimConfig& cfg);
  void advertise(const sim::SimConfig& cfg);
  void setUpMotion(const Params& p);
  void onAction(const Action::ConstPtr& msg);
  // The answer to an action that does not step: a StepInfo with its status and why.
  void refuse(const Action& action, uint8_t status, const std::string& why);
  bool onReset(ResetEpisode::Request& req, ResetEpisode::Response& res);
  void publishObservation();
  void publishStatic();
  void publishMarkers();
  void afterWorldChange();
  void physicsTick();  // continuous mode

  ros::NodeHandle nh_;
  std::unique_ptr<sim::Simulator> sim_;
  std::string world_frame_, odom_frame_, base_frame_, camera_frame_, optical_frame_;
  std::string markers_ = "faces";  // world/markers: faces (TRIANGLE_LIST) or voxels (CUBE_LIST)
  bool publish_clock_ = true;
  bool wall_clock_ = false;  // stamps from the wall clock (several sims) instead of sim time
  ros::Time stamp_;          // the current observation's stamp
  ros::Time nextStamp();     // a new observation's: sim time, or wall time (strictly increasing)
  double markers_max_mb_ = 8.0;   // world/markers' budget (MB)
  double markers_max_z_m_ = 0.0;  // surface voxels above this height are left out of the markers
  bool markers_max_z_set_ = false;  // by the parameter (else: per world, under its ceiling)
  uint64_t world_changes_ = 0;      // the simulator's count as of the latest markers
  size_t skipped_logged_ = 0;       // refused worlds of the set already logged

  image_transport::ImageTransport it_;
  // depth_pub_: the drone's depth camera (the sensor model's 16UC1 when it is on, else the true
  // 32FC1); truth_pub_: the true depth (32FC1, the reward's).
  image_transport::CameraPublisher rgb_pub_, depth_pub_, truth_pub_;
  ros::Publisher odom_pub_, step_pub_, marker_pub_, clock_pub_, episode_world_pub_;
  ros::WallTimer clock_timer_;  // republishes the standing sim time
  ros::Subscriber action_sub_;
  ros::ServiceServer reset_srv_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  sensor_msgs::CameraInfo camera_info_;  // both images: one ray per pixel, one optical frame
  Eigen::Vector3d last_displacement_ = Eigen::Vector3d::Zero();  // of the last step, world frame
  // Continuous mode (mode: continuous): velocity setpoints in, camera frames at a rate of sim time.
  bool continuous_ = false;
  std::unique_ptr<sim::Vehicle> vehicle_;  // continuous mode: the drone's velocity tracking (sim/vehicle.h)
  double physics_dt_s_ = 0.01, frame_period_s_ = 1.0 / 15, next_frame_s_ = 0.0;
  bool collided_since_frame_ = false, out_of_bounds_since_frame_ = false;
  uint32_t frame_ = 0;
  int start_draw_ = 0;  // the draw the continuous mode starts its flight at
  ros::Subscriber cmd_sub_;
  ros::WallTimer physics_timer_;
  // The camera's latency (camera_latency_s of sim time): its images, stamped when they were taken,
  // leave that much later; the ground truth (the reward's) leaves at once.
  struct DelayedFrame {
    double due_s = 0.0;
    sensor_msgs::ImagePtr depth, rgb;
    sensor_msgs::CameraInfo info;
  };
  double camera_latency_s_ = 0.0;
  std::deque<DelayedFrame> delayed_;
  void publishDelayed();  // the frames that are due
  void deliver(const sensor_msgs::ImagePtr& depth, const sensor_msgs::ImagePtr& rgb, const sensor_msgs::CameraInfo& info);
  // sync_setpoints: after each camera frame the sim's clock stands still until a setpoint arrives
  // (or sync_timeout_s of wall time passes), so the loop's latency is camera_latency_s alone,
  // whatever the policy's compute time and the machine's load.
  bool sync_setpoints_ = false, awaiting_setpoint_ = false;
  double sync_timeout_s_ = 0.5;
  ros::WallTime awaiting_since_;
  uint64_t sync_timeouts_ = 0;
  double last_yaw_change_ = 0.0;                                  // of the last step, radians
};

}  // namespace uav_dqn
