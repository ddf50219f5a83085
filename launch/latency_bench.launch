<!-- policy_node's latency benchmark (bench/deploy_latency.cpp): images of each encoding and size,
     one at a time, to deploy.launch's policy_node; prints p50 and p99 from the image's stamp to
     its action and to the setpoint that carries it, and a last line "deploy_latency: ...".
     roslaunch uav_dqn latency_bench.launch -->
<launch>
  <!-- Nothing open to the network (docs/ros.md): the nodes listen on loopback only, or on ROS_IP
       where it names another address; ROS_HOSTNAME alone leaves them as roscpp binds them. -->
  <env if="$(eval optenv('ROS_IP', '') == '' and optenv('ROS_HOSTNAME', '') == '')" name="ROS_IP" value="127.0.0.1"/>
  <env if="$(eval optenv('ROS_IP', '') != '' or optenv('ROS_HOSTNAME', '') == '')" name="LD_PRELOAD"
       value="$(eval find('uav_dqn').rsplit('/', 2)[0] + '/devel/lib/libuav_dqn_loopback.so' + (':' + optenv('LD_PRELOAD', '') if optenv('LD_PRELOAD', '') else ''))"/>
  <env if="$(eval optenv('ROS_IP', '127.0.0.1') != '127.0.0.1')" name="UAV_DQN_BIND_ADDR" value="$(optenv ROS_IP)"/>
  <arg name="checkpoint" default="$(find uav_dqn)/results/rgb_policy/policy.pt" doc="the policy to time (an RGB policy: it acts on each camera image)"/>
  <arg name="frames" default="200" doc="images per encoding and size"/>
  <include file="$(find uav_dqn)/launch/deploy.launch">
    <arg name="checkpoint" value="$(arg checkpoint)"/>
    <arg name="image" value="/bench/image"/>
    <arg name="cmd_vel" value="/bench/cmd_vel"/>
    <arg name="setpoint_frame" value="body"/>
  </include>
  <node pkg="uav_dqn" type="deploy_latency" name="deploy_latency" output="screen" required="true">
    <param name="frames" value="$(arg frames)"/>
  </node>
</launch>
