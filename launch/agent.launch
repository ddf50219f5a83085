<!-- Agents index .. count-1: sim + reward + actor, each in namespace uav<index> (included
     recursively by train.launch and evaluate-style launches). -->
<launch>
  <!-- Nothing open to the network (docs/ros.md): the nodes listen on loopback only, or on ROS_IP
       where it names another address; ROS_HOSTNAME alone leaves them as roscpp binds them. -->
  <env if="$(eval optenv('ROS_IP', '') == '' and optenv('ROS_HOSTNAME', '') == '')" name="ROS_IP" value="127.0.0.1"/>
  <env if="$(eval optenv('ROS_IP', '') != '' or optenv('ROS_HOSTNAME', '') == '')" name="LD_PRELOAD"
       value="$(eval find('uav_dqn').rsplit('/', 2)[0] + '/devel/lib/libuav_dqn_loopback.so' + (':' + optenv('LD_PRELOAD', '') if optenv('LD_PRELOAD', '') else ''))"/>
  <env if="$(eval optenv('ROS_IP', '127.0.0.1') != '127.0.0.1')" name="UAV_DQN_BIND_ADDR" value="$(optenv ROS_IP)"/>
  <arg name="index" default="0" doc="this agent's index (namespace uavINDEX); the file includes itself for index+1 .. count-1"/>
  <arg name="count" default="1" doc="how many agents (sim + reward + actor groups) to start"/>
  <arg name="world" doc="as train.launch's world"/>
  <arg name="camera" doc="camera preset (config/camera)"/>
  <arg name="appearance" doc="config/appearance preset of the sim"/>
  <arg name="actions" default="pedra" doc="the action grid (config/actions, sim.launch)"/>
  <arg name="randomize_sensor" default="false" doc="a camera with a depth camera model: its noise and holes drawn per episode (sim.launch)"/>
  <arg name="seed" doc="the run's seed; agent i seeds its sim and actor with seed * 100 + i"/>
  <arg name="algorithm_file" doc="the algorithm YAML the actors act with"/>
  <arg name="max_episode_steps" doc="time limit of an episode (a truncation)"/>
  <arg name="max_iterations" default="0" doc="the actors stop acting at this many env steps; 0: no limit"/>
  <arg name="precision" default="" doc="the actors' network precision; empty: the algorithm file's"/>
  <arg name="camera_topic" default="camera/rgb/image_raw" doc="the image topic the actor reads (remap for a real camera)"/>
  <arg name="ns" value="uav$(arg index)"/>

  <include file="$(find uav_dqn)/launch/sim.launch">
    <arg name="ns" value="$(arg ns)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="appearance" value="$(arg appearance)"/>
    <arg name="actions" value="$(arg actions)"/>
    <arg name="randomize_sensor" value="$(arg randomize_sensor)"/>
    <arg name="seed" value="$(eval arg('seed') * 100 + arg('index'))"/>
    <!-- One sim: sim time (reproducible lock-step); several: one wall-clock time base for all. -->
    <arg name="clock" value="$(eval 'sim' if arg('count') == 1 else 'wall')"/>
  </include>
  <group ns="$(arg ns)">
    <node pkg="uav_dqn" type="actor_node" name="actor" output="screen" required="true">
      <param name="algorithm" value="$(arg algorithm_file)"/>
      <param name="seed" value="$(eval arg('seed') * 100 + arg('index'))"/>
      <param name="max_episode_steps" value="$(arg max_episode_steps)"/>
      <param name="max_iterations" value="$(arg max_iterations)"/>
      <param name="precision" value="$(arg precision)"/>
      <remap from="camera/rgb/image_raw" to="$(arg camera_topic)"/>
    </node>
  </group>

  <include if="$(eval arg('index') + 1 &lt; arg('count'))" file="$(find uav_dqn)/launch/agent.launch">
    <arg name="index" value="$(eval arg('index') + 1)"/>
    <arg name="count" value="$(arg count)"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="appearance" value="$(arg appearance)"/>
    <arg name="actions" value="$(arg actions)"/>
    <arg name="randomize_sensor" value="$(arg randomize_sensor)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="algorithm_file" value="$(arg algorithm_file)"/>
    <arg name="max_episode_steps" value="$(arg max_episode_steps)"/>
    <arg name="max_iterations" value="$(arg max_iterations)"/>
    <arg name="precision" value="$(arg precision)"/>
  </include>
</launch>
