// The actor node: see actor/actor_ros.h.
#include <ros/ros.h>

#include "actor/actor_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "actor");
  // The handles outlive the try block: the last handle's end shuts roscpp (and its logging) down.
  ros::NodeHandle nh, pnh("~");
  try {
    uav_dqn::ActorRos node(nh, pnh);
    if (!node.start()) return 1;
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("actor: %s", e.what());
    return 1;
  }
  return 0;
}
