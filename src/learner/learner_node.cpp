// The learner node: see learner/learner_ros.h. Ends by itself at max_iterations.
#include <ros/ros.h>

#include "learner/learner_ros.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "learner");
  // The handles outlive the try block: the last handle's end shuts roscpp (and its logging) down.
  ros::NodeHandle nh("~"), pnh("~");
  try {
    uav_dqn::LearnerRos node(nh, pnh);
    ros::AsyncSpinner spinner(2);  // intake and services never wait for an update
    spinner.start();
    while (ros::ok() && !node.done()) ros::WallDuration(0.05).sleep();
    spinner.stop();
  } catch (const std::exception& e) {
    ROS_FATAL("learner: %s", e.what());
    return 1;
  }
  ros::shutdown();
  return 0;
}
