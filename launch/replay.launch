<!-- Offline replay: a recorded bag played into a policy loaded from a checkpoint, evaluated on
     exactly the recorded observations (per step: its action and Q-values, agreement with the
     recorded action, TD error against the recorded rewards).
     roslaunch uav_dqn replay.launch bag:="$(echo RUN/train_0_*.bag)" checkpoint:=RUN/checkpoint.pt
     The bag starts paused and replay_node starts it once it is connected. The recorded topics are
     played under /recorded (e.g. /recorded/uav0/experience) so that they never meet live ones; the
     outputs are uav_dqn/ReplayStep on /replay/steps and BAG_replay.csv.
     Ends by itself when every recorded observation has been replayed. -->
<launch>
  <!-- Nothing open to the network (docs/ros.md): the nodes listen on loopback only, or on ROS_IP
       where it names another address; ROS_HOSTNAME alone leaves them as roscpp binds them. -->
  <env if="$(eval optenv('ROS_IP', '') == '' and optenv('ROS_HOSTNAME', '') == '')" name="ROS_IP" value="127.0.0.1"/>
  <env if="$(eval optenv('ROS_IP', '') != '' or optenv('ROS_HOSTNAME', '') == '')" name="LD_PRELOAD"
       value="$(eval find('uav_dqn').rsplit('/', 2)[0] + '/devel/lib/libuav_dqn_loopback.so' + (':' + optenv('LD_PRELOAD', '') if optenv('LD_PRELOAD', '') else ''))"/>
  <env if="$(eval optenv('ROS_IP', '127.0.0.1') != '127.0.0.1')" name="UAV_DQN_BIND_ADDR" value="$(optenv ROS_IP)"/>
  <arg name="bag" doc="a recorded run (train_N.bag, flights_N.bag) with */experience; the chunks of a split bag: their paths separated by spaces; relative paths are taken from the directory roslaunch was started in (as for every path here)"/>
  <arg name="checkpoint" doc="the checkpoint.pt (or exported policy) of the policy to replay"/>
  <arg name="algorithm" default="" doc="the checkpoint's algorithm YAML; empty: algorithm.yaml beside the checkpoint"/>
  <arg name="rate" default="1.0" doc="playback speed (rosbag play -r); the replay holds up to a million queued messages"/>
  <arg name="prefix" default="/recorded" doc="namespace of the played topics"/>
  <arg name="out" default="" doc="per-step CSV; empty: BAG_replay.csv beside the bag"/>

  <param name="/use_sim_time" value="true"/>
  <arg name="bags" default="$(eval ' '.join(map(lambda b, pwd=optenv('PWD', '.'): b if b.startswith('/') else pwd + '/' + b, arg('bag').split())))" doc="derived: bag as absolute paths (leave as is)"/>
  <node pkg="rosbag" type="play" name="player" output="log"
        args="--pause --clock --quiet --prefix $(arg prefix) --queue 1000000 -r $(arg rate) $(arg bags)"/>
  <node pkg="uav_dqn" type="replay_node" name="replay" output="screen" required="true">
    <param name="bag" value="$(arg bags)"/>
    <param name="checkpoint" value="$(eval (arg('checkpoint') if arg('checkpoint') == '' or arg('checkpoint').startswith('/') else optenv('PWD', '.') + '/' + arg('checkpoint')))"/>
    <param name="algorithm" value="$(eval (arg('algorithm') if arg('algorithm') == '' or arg('algorithm').startswith('/') else optenv('PWD', '.') + '/' + arg('algorithm')))"/>
    <param name="prefix" value="$(arg prefix)"/>
    <param name="out" value="$(eval (arg('out') if arg('out') == '' or arg('out').startswith('/') else optenv('PWD', '.') + '/' + arg('out')))"/>
  </node>
</launch>
