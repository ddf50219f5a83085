<!-- The simulator and the reward node of one agent, in its own namespace.
     roslaunch uav_dqn sim.launch world:=compact_living_room rviz:=true -->
<launch>
  <!-- Nothing open to the network (docs/ros.md): the nodes listen on loopback only, or on ROS_IP
       where it names another address; ROS_HOSTNAME alone leaves them as roscpp binds them. -->
  <env if="$(eval optenv('ROS_IP', '') == '' and optenv('ROS_HOSTNAME', '') == '')" name="ROS_IP" value="127.0.0.1"/>
  <env if="$(eval optenv('ROS_IP', '') != '' or optenv('ROS_HOSTNAME', '') == '')" name="LD_PRELOAD"
       value="$(eval find('uav_dqn').rsplit('/', 2)[0] + '/devel/lib/libuav_dqn_loopback.so' + (':' + optenv('LD_PRELOAD', '') if optenv('LD_PRELOAD', '') else ''))"/>
  <env if="$(eval optenv('ROS_IP', '127.0.0.1') != '127.0.0.1')" name="UAV_DQN_BIND_ADDR" value="$(optenv ROS_IP)"/>
  <arg name="world" default="long_corridor" doc="a world or a set of worlds, space-separated: embedded names, FAMILY:SEED or FAMILY:FIRST-LAST (rooms, corridor, hall, office, mixed; random = rooms), .yaml paths, .bt/.ot files (docs/simulator.md, World sets)"/>
  <arg name="camera" default="pedra" doc="camera preset in config/camera: pedra (the paper's 320x180, perfect depth), small (103x103, faster) or d435 (a RealSense D435's depth through the depth camera model: 16UC1, noise, holes)"/>
  <arg name="actions" default="pedra" doc="the action grid, a preset in config/actions (pedra: the paper's 5 x 5 of 0.4 m steps); a policy flies the one it was trained with"/>
  <arg name="reward_config" default="$(find uav_dqn)/config/reward.yaml" doc="the reward's thresholds (Eqs. 9-13): the reward node and the sim's start check read this file"/>
  <arg name="clean_depth" default="false" doc="a camera with a depth camera model (d435): switch the model off, so that camera/depth/image_raw carries the true depth (32FC1) of the same camera"/>
  <arg name="randomize_sensor" default="false" doc="a camera with a depth camera model (d435): draw its noise and holes per episode within the preset's ranges (training) instead of its nominal values"/>
  <arg name="appearance" default="fixed" doc="config/appearance: fixed | randomized (per episode, training) | unseen (looks never trained on)"/>
  <arg name="ns" default="uav0" doc="the agent's namespace"/>
  <arg name="seed" default="0" doc="seeds the start draws and the looks"/>
  <arg name="clock" default="sim" doc="sim: lock-step sim time on /clock (one sim per ROS graph); wall: stamps from the wall clock (several sims)"/>
  <arg name="save_octomap" default="" doc="if set, the world is also saved as this .ot file"/>
  <arg name="unknown_space" default="occupied" doc="a scan's (.bt/.ot) unknown space: occupied (no starts there, solid to fly and to see) or free"/>
  <arg name="rviz" default="false" doc="open rviz with rviz/uav_dqn.rviz"/>
  <arg name="markers" default="faces" doc="world/markers: faces (a TRIANGLE_LIST of the face rectangles) or voxels (a CUBE_LIST, large)"/>
  <arg name="start_jitter_m" default="0.0" doc="drawn starts: a world start moved by up to this much (m)"/>
  <arg name="start_jitter_yaw_deg" default="0.0" doc="drawn starts: ... and turned by up to this much"/>
  <arg name="world_order" default="random" doc="a set of worlds: random (each block of episodes in a world drawn from the seed) or cycle (block b in the set's world b, as the benchmark flies)"/>
  <arg name="mode" default="lockstep" doc="lockstep (an Action moves the drone one step: training, evaluation) or continuous (it follows velocity setpoints on cmd_vel, the camera at camera_rate_hz: deploy.launch's closed loop)"/>
  <arg name="camera_rate_hz" default="15" doc="continuous mode: camera frames per second of sim time"/>
  <arg name="camera_latency_s" default="0.0" doc="continuous mode: the camera's latency: its images (stamped when taken) leave this much sim time later; the ground truth at once"/>
  <arg name="cmd_frame" default="local" doc="continuous mode: how cmd_vel's twist is read, as MAVROS's setpoint_velocity reads it: local (its default: the local frame's axes) or body (mav_frame BODY_NED: base_link's)"/>
  <arg name="real_time_factor" default="1.0" doc="continuous mode: sim seconds per wall second"/>
  <arg name="sync_setpoints" default="false" doc="continuous mode: after each camera frame the clock stands still until a setpoint arrives (at most sync_timeout_s of wall time), so the loop's latency is camera_latency_s alone, whatever the policy's compute time"/>
  <arg name="sync_timeout_s" default="0.5" doc="continuous mode with sync_setpoints: wall seconds the clock waits for a setpoint before it goes on (a warning says how often)"/>
  <arg name="start_draw" default="0" doc="continuous mode: the flight starts at the start of this draw (as evaluate.launch's flight START_DRAW)"/>
  <arg name="world_block_episodes" default="20" doc="a set of worlds: episodes (draws) flown in one world before the next is drawn"/>

  <param name="/use_sim_time" value="$(eval arg('clock') == 'sim')"/>
  <group ns="$(arg ns)">
    <node pkg="uav_dqn" type="sim_node" name="sim" output="screen" required="true">
      <rosparam command="load" file="$(find uav_dqn)/config/sim.yaml"/>
      <rosparam command="load" file="$(find uav_dqn)/config/actions/$(arg actions).yaml"/>
      <rosparam command="load" file="$(find uav_dqn)/config/camera/$(arg camera).yaml" ns="/$(arg ns)"/>
      <rosparam command="load" file="$(find uav_dqn)/config/appearance/$(arg appearance).yaml"/>
      <rosparam command="load" file="$(arg reward_config)" ns="reward"/>
      <param name="world" value="$(arg world)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="clock" value="$(arg clock)"/>
      <param name="markers" value="$(arg markers)"/>
      <param name="save_octomap" value="$(arg save_octomap)"/>
      <param name="unknown_space" value="$(arg unknown_space)"/>
      <param name="start_jitter_m" value="$(arg start_jitter_m)"/>
      <param name="start_jitter_yaw_deg" value="$(arg start_jitter_yaw_deg)"/>
      <param name="world_order" value="$(arg world_order)"/>
      <param name="mode" value="$(arg mode)"/>
      <param name="camera_rate_hz" value="$(arg camera_rate_hz)"/>
      <param name="camera_latency_s" value="$(arg camera_latency_s)"/>
      <param name="cmd_frame" value="$(arg cmd_frame)"/>
      <param name="real_time_factor" value="$(arg real_time_factor)"/>
      <param name="sync_setpoints" value="$(arg sync_setpoints)"/>
      <param name="sync_timeout_s" value="$(arg sync_timeout_s)"/>
      <param name="start_draw" value="$(arg start_draw)"/>
      <param name="world_block_episodes" value="$(arg world_block_episodes)"/>
      <param name="depth_sensor/randomize" value="$(arg randomize_sensor)"/>
      <param if="$(arg clean_depth)" name="depth_sensor/enabled" value="false"/>
    </node>
    <node pkg="uav_dqn" type="reward_node" name="reward" output="screen" required="true">
      <rosparam command="load" file="$(arg reward_config)"/>
    </node>
  </group>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find uav_dqn)/rviz/uav_dqn.rviz"/>
</launch>
