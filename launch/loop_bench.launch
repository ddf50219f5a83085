<!-- Lock-step loop benchmark over ROS topics: sim + reward + a trivial (scripted) actor that joins
     the RGB image, the reward and the step info of every step. Prints
     "loop_bench: steps_per_s=..." at the end.   roslaunch uav_dqn loop_bench.launch -->
<launch>
  <!-- Nothing open to the network (docs/ros.md): the nodes listen on loopback only, or on ROS_IP
       where it names another address; ROS_HOSTNAME alone leaves them as roscpp binds them. -->
  <env if="$(eval optenv('ROS_IP', '') == '' and optenv('ROS_HOSTNAME', '') == '')" name="ROS_IP" value="127.0.0.1"/>
  <env if="$(eval optenv('ROS_IP', '') != '' or optenv('ROS_HOSTNAME', '') == '')" name="LD_PRELOAD"
       value="$(eval find('uav_dqn').rsplit('/', 2)[0] + '/devel/lib/libuav_dqn_loopback.so' + (':' + optenv('LD_PRELOAD', '') if optenv('LD_PRELOAD', '') else ''))"/>
  <env if="$(eval optenv('ROS_IP', '127.0.0.1') != '127.0.0.1')" name="UAV_DQN_BIND_ADDR" value="$(optenv ROS_IP)"/>
  <arg name="camera" default="small" doc="camera preset: small (103x103) or pedra (320x180)"/>
  <arg name="steps" default="5000" doc="lock-step iterations to time"/>
  <include file="$(find uav_dqn)/launch/sim.launch">
    <arg name="camera" value="$(arg camera)"/>
  </include>
  <node ns="uav0" pkg="uav_dqn" type="scripted_actor" name="actor" output="screen" required="true">
    <rosparam param="actions">[12, 11, 13, 12, 7, 17]</rosparam>
    <param name="steps" value="$(arg steps)"/>
    <param name="print" value="false"/>
    <param name="bench" value="true"/>
  </node>
</launch>
