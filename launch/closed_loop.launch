<!-- Validation flights in the closed loop toward a real drone: the sim's continuous mode (it follows
     velocity setpoints, the camera at camera_rate_hz of sim time) and policy_node flying a trained
     policy from that camera; flight i starts where evaluate.launch's flight i of the same seed does,
     so the two loops compare flight by flight (docs/ros.md, "Flying a real drone").
     roslaunch uav_dqn closed_loop.launch checkpoint:=results/policy/policy.pt camera:=d435 depth:=/uav0/camera/depth/image_raw flights:=50 run_dir:=/tmp/cl
     roslaunch uav_dqn closed_loop.launch checkpoint:=results/rgb_policy/policy.pt flights:=50 run_dir:=/tmp/cl_rgb   (an RGB policy)
     Ends by itself after the last flight: RUN_DIR/flights.csv. -->
<launch>
  <!-- Nothing open to the network (docs/ros.md): the nodes listen on loopback only, or on ROS_IP
       where it names another address; ROS_HOSTNAME alone leaves them as roscpp binds them. -->
  <env if="$(eval optenv('ROS_IP', '') == '' and optenv('ROS_HOSTNAME', '') == '')" name="ROS_IP" value="127.0.0.1"/>
  <env if="$(eval optenv('ROS_IP', '') != '' or optenv('ROS_HOSTNAME', '') == '')" name="LD_PRELOAD"
       value="$(eval find('uav_dqn').rsplit('/', 2)[0] + '/devel/lib/libuav_dqn_loopback.so' + (':' + optenv('LD_PRELOAD', '') if optenv('LD_PRELOAD', '') else ''))"/>
  <env if="$(eval optenv('ROS_IP', '127.0.0.1') != '127.0.0.1')" name="UAV_DQN_BIND_ADDR" value="$(optenv ROS_IP)"/>
  <arg name="checkpoint" doc="a training run's checkpoint.pt or an exported policy; a relative path is taken from the directory roslaunch was started in"/>
  <arg name="run_dir" doc="where flights.csv goes (relative: from the directory roslaunch was started in)"/>
  <arg name="world" default="long_corridor" doc="the world (as sim.launch's; a set such as rooms:900000-900049 flies flight i in its world i, as evaluate.launch)"/>
  <arg name="camera" default="pedra" doc="the camera preset the policy was trained with"/>
  <arg name="actions" default="pedra" doc="the action grid the policy was trained with (a preset in config/actions), for the sim and policy_node"/>
  <arg name="camera_rate_hz" default="15" doc="camera frames per second of sim time"/>
  <arg name="camera_latency_s" default="0.0" doc="the camera's latency (sim time from taking an image to its arrival)"/>
  <arg name="real_time_factor" default="1.0" doc="sim seconds per wall second (policy_node must keep up with the frames, unless sync_setpoints)"/>
  <arg name="sync_setpoints" default="false" doc="the sim's clock waits for policy_node's setpoint after each frame: the loop's latency is camera_latency_s alone, the same on any machine and at any real_time_factor (for latency studies); false: policy_node's compute time adds to it, as on a drone"/>
  <arg name="depth" default="" doc="the sim's depth topic for policy_node (e.g. /uav0/camera/depth/image_raw): needed by a policy that sees depth, and turns on the depth stop; empty: none"/>
  <arg name="speed_mps" default="1.0" doc="policy_node's speed along the action's path (m/s)"/>
  <arg name="setpoint_frame" default="local" doc="local (MAVROS's default: the sim reads cmd_vel in the local frame, policy_node rotates by the odometry's heading) or body (both in base_link, as MAVROS with mav_frame BODY_NED)"/>
  <arg name="flights" default="5" doc="flights to fly (flight i from the sim's draw i)"/>
  <arg name="seed" default="1000" doc="seeds the starts (evaluate.launch's default: the same starts)"/>
  <arg name="start_jitter_m" default="0.5" doc="each flight's start: a world start moved by up to this much (as evaluate.launch)"/>
  <arg name="start_jitter_yaw_deg" default="20" doc="... and turned by up to this much"/>
  <arg name="distance_cap_m" default="100.0" doc="a flight that gets this far (or to the world's end) ends as a success"/>
  <arg name="max_flight_s" default="300" doc="a flight that lasts this long (sim time) ends as a timeout"/>
  <arg name="checkpoint_path" default="$(eval arg('checkpoint') if arg('checkpoint').startswith('/') else optenv('PWD', '.') + '/' + arg('checkpoint'))" doc="derived: checkpoint as an absolute path (leave as is)"/>

  <include file="$(find uav_dqn)/launch/sim.launch">
    <arg name="mode" value="continuous"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="actions" value="$(arg actions)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="start_jitter_m" value="$(arg start_jitter_m)"/>
    <arg name="start_jitter_yaw_deg" value="$(arg start_jitter_yaw_deg)"/>
    <arg name="camera_rate_hz" value="$(arg camera_rate_hz)"/>
    <arg name="camera_latency_s" value="$(arg camera_latency_s)"/>
    <arg name="real_time_factor" value="$(arg real_time_factor)"/>
    <arg name="sync_setpoints" value="$(arg sync_setpoints)"/>
    <arg name="cmd_frame" value="$(arg setpoint_frame)"/>
    <arg name="world_order" value="cycle"/>
    <arg name="world_block_episodes" value="1"/>
  </include>
  <include file="$(find uav_dqn)/launch/deploy.launch">
    <arg name="checkpoint" value="$(arg checkpoint_path)"/>
    <arg name="actions" value="$(arg actions)"/>
    <arg name="image" value="/uav0/camera/rgb/image_raw"/>
    <arg name="cmd_vel" value="/uav0/cmd_vel"/>
    <arg name="odom" value="/uav0/odom"/>
    <arg name="setpoint_frame" value="$(arg setpoint_frame)"/>
    <arg name="depth" value="$(arg depth)"/>
    <arg name="speed_mps" value="$(arg speed_mps)"/>
    <arg name="max_speed_mps" value="$(arg speed_mps)"/>
    <arg name="max_yaw_rate_deg_s" value="90"/>
  </include>
  <node pkg="uav_dqn" type="closed_loop_flights.py" name="closed_loop_flights" output="screen" required="true">
    <param name="flights" value="$(arg flights)"/>
    <param name="distance_cap_m" value="$(arg distance_cap_m)"/>
    <param name="max_flight_s" value="$(arg max_flight_s)"/>
    <param name="run_dir" value="$(eval arg('run_dir') if arg('run_dir').startswith('/') else optenv('PWD', '.') + '/' + arg('run_dir'))"/>
  </node>
</launch>
