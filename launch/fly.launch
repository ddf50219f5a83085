<!-- Flies a fixed action sequence through the simulator and prints what the drone sees and earns.
     roslaunch uav_dqn fly.launch steps:=200 -->
<launch>
  <!-- Nothing open to the network (docs/ros.md): the nodes listen on loopback only, or on ROS_IP
       where it names another address; ROS_HOSTNAME alone leaves them as roscpp binds them. -->
  <env if="$(eval optenv('ROS_IP', '') == '' and optenv('ROS_HOSTNAME', '') == '')" name="ROS_IP" value="127.0.0.1"/>
  <env if="$(eval optenv('ROS_IP', '') != '' or optenv('ROS_HOSTNAME', '') == '')" name="LD_PRELOAD"
       value="$(eval find('uav_dqn').rsplit('/', 2)[0] + '/devel/lib/libuav_dqn_loopback.so' + (':' + optenv('LD_PRELOAD', '') if optenv('LD_PRELOAD', '') else ''))"/>
  <env if="$(eval optenv('ROS_IP', '127.0.0.1') != '127.0.0.1')" name="UAV_DQN_BIND_ADDR" value="$(optenv ROS_IP)"/>
  <arg name="world" default="long_corridor" doc="a world or a set of worlds, space-separated: embedded names, FAMILY:SEED or FAMILY:FIRST-LAST (rooms, corridor, hall, office, mixed; random = rooms), .yaml paths, .bt/.ot files (docs/simulator.md, World sets)"/>
  <arg name="camera" default="pedra" doc="pedra (320x180), small (103x103) or d435 (a depth camera model)"/>
  <arg name="steps" default="80" doc="actions to take before the scripted actor ends"/>
  <arg name="actions" default="[12, 12, 12, 11, 12, 13, 12, 7, 12, 17]" doc="cycled action indices"/>
  <arg name="start_index" default="1" doc="start pose of the world (0 is the paper's), -1 for seeded random"/>
  <arg name="rviz" default="false" doc="open rviz with rviz/uav_dqn.rviz"/>

  <include file="$(find uav_dqn)/launch/sim.launch">
    <arg name="world" value="$(arg world)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="rviz" value="$(arg rviz)"/>
  </include>
  <node ns="uav0" pkg="uav_dqn" type="scripted_actor" name="actor" output="screen" required="true">
    <rosparam param="actions" subst_value="true">$(arg actions)</rosparam>
    <param name="steps" value="$(arg steps)"/>
    <param name="start_index" value="$(arg start_index)"/>
  </node>
</launch>
