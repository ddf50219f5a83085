<!-- A trained policy flying from a live camera, toward a real drone: policy_node turns every camera
     image into an action and streams velocity setpoints (geometry_msgs/TwistStamped, body frame) at
     rate_hz, as PX4's offboard mode wants them through MAVROS (docs/ros.md, "Flying a real drone").
     It starts disabled (zero twist); enable it once the setpoints stream and the vehicle is in
     offboard mode:
       rostopic pub -1 /policy_node/enable std_msgs/Bool true    (or: rosservice call /policy_node/set_enabled true)
     roslaunch uav_dqn deploy.launch checkpoint:=results/policy/policy.pt depth:=/camera/depth/image_rect_raw    (the depth policy)
     roslaunch uav_dqn deploy.launch checkpoint:=results/rgb_policy/policy.pt image:=/camera/color/image_raw  (an RGB policy) -->
<launch>
  <!-- Nothing open to the network (docs/ros.md): the nodes listen on loopback only, or on ROS_IP
       where it names another address; ROS_HOSTNAME alone leaves them as roscpp binds them. -->
  <env if="$(eval optenv('ROS_IP', '') == '' and optenv('ROS_HOSTNAME', '') == '')" name="ROS_IP" value="127.0.0.1"/>
  <env if="$(eval optenv('ROS_IP', '') != '' or optenv('ROS_HOSTNAME', '') == '')" name="LD_PRELOAD"
       value="$(eval find('uav_dqn').rsplit('/', 2)[0] + '/devel/lib/libuav_dqn_loopback.so' + (':' + optenv('LD_PRELOAD', '') if optenv('LD_PRELOAD', '') else ''))"/>
  <env if="$(eval optenv('ROS_IP', '127.0.0.1') != '127.0.0.1')" name="UAV_DQN_BIND_ADDR" value="$(optenv ROS_IP)"/>
  <arg name="checkpoint" doc="a training run's checkpoint.pt or an exported policy; a relative path is taken from the directory roslaunch was started in"/>
  <arg name="algorithm" default="" doc="the checkpoint's algorithm YAML; empty: algorithm.yaml beside the checkpoint"/>
  <arg name="image" default="/camera/color/image_raw" doc="the camera's image topic (any size; rgb8, bgr8, rgba8, bgra8 or mono8)"/>
  <arg name="image_transport" default="raw" doc="raw | compressed | theora: how the image arrives"/>
  <arg name="depth" default="" doc="a depth image topic (32FC1 metres or 16UC1 millimetres): hover while the view ahead is under the reward's crash threshold; required for a policy that sees depth (network.input depth or rgbd); empty: no depth stop"/>
  <arg name="odom" default="/mavros/local_position/odom" doc="the vehicle's odometry (nav_msgs/Odometry): the heading that turns the body-frame command into local-frame setpoints, and the pose of position setpoints"/>
  <arg name="setpoints" default="velocity" doc="velocity (TwistStamped on cmd_vel) or position (the next step's pose on setpoint_position, in the odometry's frame)"/>
  <arg name="setpoint_frame" default="local" doc="velocity setpoints in the local frame (MAVROS setpoint_velocity's default reading; rotated by the heading from odom, zero without fresh odometry) or body (base_link: set MAVROS's setpoint_velocity/mav_frame to BODY_NED)"/>
  <arg name="cmd_vel" default="$(eval '/mavros/setpoint_velocity/cmd_vel' if arg('setpoints') == 'velocity' else '/policy_node/cmd_vel')" doc="where the velocity setpoints go: MAVROS' topic, or with setpoints:=position /policy_node/cmd_vel (for monitoring: one kind of setpoint reaches the vehicle)"/>
  <arg name="setpoint_position" default="/mavros/setpoint_position/local" doc="where the position setpoints go (setpoints:=position; MAVROS' topic by default)"/>
  <arg name="speed_mps" default="0.5" doc="speed along the action's path (m/s)"/>
  <arg name="max_speed_mps" default="1.0" doc="forward speed at most (m/s)"/>
  <arg name="max_climb_mps" default="0.5" doc="climb or descent rate at most (m/s)"/>
  <arg name="max_yaw_rate_deg_s" default="60" doc="yaw rate at most (deg/s)"/>
  <arg name="rate_hz" default="20" doc="setpoints per second, whatever the camera's rate (PX4 needs more than 2)"/>
  <arg name="image_timeout_s" default="0.5" doc="zero twist (hover) while the newest image is older than this"/>
  <arg name="frame_id" default="base_link" doc="the body frame's name (REP 103), the frame of setpoint_frame:=body twists"/>
  <arg name="reward_config" default="$(find uav_dqn)/config/reward.yaml" doc="the reward's thresholds, the depth stop's (the file the reward node reads in training)"/>
  <arg name="actions" default="pedra" doc="the action grid the policy was trained with (a preset in config/actions); one that is not its training.yaml's is refused"/>
  <arg name="trained_camera" default="" doc="the camera preset the policy was trained with (config/camera: pedra, small, d435); empty: training.yaml's beside the checkpoint. Images wider than its field of view (from their camera_info) are cropped to it"/>
  <arg name="enabled" default="false" doc="start enabled (only for simulation: a real vehicle should be enabled by hand)"/>
  <arg name="checkpoint_path" default="$(eval arg('checkpoint') if arg('checkpoint').startswith('/') else optenv('PWD', '.') + '/' + arg('checkpoint'))" doc="derived: checkpoint as an absolute path (leave as is)"/>

  <node pkg="uav_dqn" type="policy_node" name="policy_node" output="screen" required="true">
    <rosparam command="load" file="$(find uav_dqn)/config/actions/$(arg actions).yaml"/>
    <rosparam command="load" file="$(arg reward_config)" ns="reward"/>
    <param name="checkpoint" value="$(arg checkpoint_path)"/>
    <param name="algorithm" value="$(arg algorithm)"/>
    <param name="depth_stop" value="$(eval arg('depth') != '')"/>
    <param name="position_setpoint" value="$(eval arg('setpoints') == 'position')"/>
    <param name="setpoint_frame" value="$(arg setpoint_frame)"/>
    <param name="speed_mps" value="$(arg speed_mps)"/>
    <param name="max_speed_mps" value="$(arg max_speed_mps)"/>
    <param name="max_climb_mps" value="$(arg max_climb_mps)"/>
    <param name="max_yaw_rate_deg_s" value="$(arg max_yaw_rate_deg_s)"/>
    <param name="rate_hz" value="$(arg rate_hz)"/>
    <param name="image_timeout_s" value="$(arg image_timeout_s)"/>
    <param name="frame_id" value="$(arg frame_id)"/>
    <param name="enabled" value="$(arg enabled)"/>
    <param name="trained_camera" value="$(arg trained_camera)"/>
    <param name="image_transport" value="$(arg image_transport)"/>
    <remap from="image" to="$(arg image)"/>
    <remap from="depth" to="$(eval arg('depth') if arg('depth') != '' else 'depth')"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
    <remap from="odom" to="$(arg odom)"/>
    <remap from="setpoint_position" to="$(arg setpoint_position)"/>
  </node>
</launch>
