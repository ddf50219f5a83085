<?xml version="1.0"?>
<package format="2">
  <name>uav_dqn</name>
  <version>0.1.0</version>
  <description>
    Improved Double DQN for autonomous indoor obstacle avoidance of a UAV, trained and evaluated
    in a fast OctoMap simulator of its own (ray-cast RGB-D camera, Bullet collision, lock-step).
  </description>
  <maintainer email="uav_dqn@example.org">uav_dqn developers</maintainer>
  <license>BSD-3-Clause</license>

  <buildtool_depend>catkin</buildtool_depend>

  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>

  <depend>roscpp</depend>
  <depend>roslib</depend>
  <depend>rosbag</depend>
  <depend>std_srvs</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>sensor_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <depend>tf2_msgs</depend>
  <depend>image_transport</depend>
  <depend>cv_bridge</depend>
  <depend>message_filters</depend>
  <depend>octomap</depend>
  <depend>eigen</depend>
  <depend>bullet</depend>
  <depend>yaml-cpp</depend>

  <exec_depend>rviz</exec_depend>
  <exec_depend>topic_tools</exec_depend>
  <exec_depend>python3-matplotlib</exec_depend>

  <test_depend>rostest</test_depend>
  <test_depend>gtest</test_depend>
</package>
