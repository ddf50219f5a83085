<!-- Validation flights (the paper's Tables 4-5): a trained policy flies greedy episodes up to a
     distance cap (or the end of the world from that start: the start's reach_m); the flights are
     recorded and reported. Flight i starts at the sim's draw i: one of the world's start poses,
     moved by up to start_jitter_m and turned by up to start_jitter_yaw_deg, so that every flight
     is its own sample.
     roslaunch uav_dqn evaluate.launch checkpoint:=RUN/checkpoint.pt flights:=10
     roslaunch uav_dqn evaluate.launch policy:=reactive world:=compact_living_room
     Flight i starts at the same pose for every policy of the same world and seed. Ends by itself
     after the last flight: RUN_DIR/flights.csv, flights.md and flights_0.bag. -->
<launch>
  <!-- Nothing open to the network (docs/ros.md): the nodes listen on loopback only, or on ROS_IP
       where it names another address; ROS_HOSTNAME alone leaves them as roscpp binds them. -->
  <env if="$(eval optenv('ROS_IP', '') == '' and optenv('ROS_HOSTNAME', '') == '')" name="ROS_IP" value="127.0.0.1"/>
  <env if="$(eval optenv('ROS_IP', '') != '' or optenv('ROS_HOSTNAME', '') == '')" name="LD_PRELOAD"
       value="$(eval find('uav_dqn').rsplit('/', 2)[0] + '/devel/lib/libuav_dqn_loopback.so' + (':' + optenv('LD_PRELOAD', '') if optenv('LD_PRELOAD', '') else ''))"/>
  <env if="$(eval optenv('ROS_IP', '127.0.0.1') != '127.0.0.1')" name="UAV_DQN_BIND_ADDR" value="$(optenv ROS_IP)"/>
  <arg name="checkpoint" default="" doc="a training run's checkpoint.pt or an exported policy; a relative path is taken from the directory roslaunch was started in"/>
  <arg name="policy" default="network" doc="network (the checkpoint) | random | reactive | gap (reference policies: docs/evaluation.md)"/>
  <arg name="algorithm" default="" doc="the checkpoint's algorithm YAML (relative: from the directory roslaunch was started in); empty: algorithm.yaml beside the checkpoint"/>
  <arg name="world" default="long_corridor" doc="a world or a set of worlds, space-separated: embedded names, FAMILY:SEED or FAMILY:FIRST-LAST (rooms, corridor, hall, office, mixed; random = rooms), .yaml paths, .bt/.ot files (docs/simulator.md, World sets)"/>
  <arg name="camera" default="pedra" doc="pedra (the paper's 320x180), small or d435 (a depth camera model, at its nominal values); the one the policy was trained with"/>
  <arg name="actions" default="pedra" doc="the action grid (a preset in config/actions), the one the policy was trained with (its training.yaml's: another is refused)"/>
  <arg name="appearance" default="fixed" doc="fixed | unseen (looks never drawn in training) | randomized"/>
  <arg name="clean_depth" default="false" doc="a camera with a depth camera model (d435): fly with its true depth instead (the model switched off)"/>
  <arg name="seed" default="1000" doc="seeds the start poses (and the random policy)"/>
  <arg name="flights" default="5" doc="validation flights to fly (flight i starts at the sim's draw i of seed)"/>
  <arg name="distance_cap_m" default="100.0" doc="a flight that gets this far (or to the world's end) ends as a success"/>
  <arg name="start_jitter_m" default="0.5" doc="each flight's start: a world start moved by up to this much"/>
  <arg name="start_jitter_yaw_deg" default="20" doc="... and turned by up to this much"/>
  <arg name="world_order" default="cycle" doc="a set of worlds: cycle (flight i in the set's world i, modulo its size) or random (drawn from the seed)"/>
  <arg name="world_block_episodes" default="1" doc="a set of worlds: flights flown in one world before the next"/>
  <arg name="max_episode_steps" default="2000" doc="a flight that lasts this many steps ends (a timeout)"/>
  <arg name="record" default="true" doc="record the flights in flights_0.bag (needed by flight_steps and replay.launch)"/>
  <arg name="record_observations" default="true" doc="Experience (observations, actions) in the bag, for replay.launch"/>
  <arg name="runs_root" default="$(env HOME)/uav_dqn_runs" doc="where flights go when there is no checkpoint (reference policies)"/>
  <arg name="run_dir" default="" doc="where the flights go (relative: from the directory roslaunch was started in); empty: a new flights_TIMESTAMP_POLICY beside the checkpoint (or under runs_root)"/>
  <arg name="rviz" default="false" doc="open rviz with rviz/uav_dqn.rviz"/>
  <arg name="listeners" default="0" doc="more subscribers of episode_stats to wait for before the first flight (tests, dashboards)"/>
  <arg name="checkpoint_path" default="$(eval arg('checkpoint') if arg('checkpoint') == '' or arg('checkpoint').startswith('/') else optenv('PWD', '.') + '/' + arg('checkpoint'))" doc="derived: checkpoint as an absolute path (leave as is)"/>
  <arg name="algorithm_file" default="$(eval (arg('algorithm') if arg('algorithm') == '' or arg('algorithm').startswith('/') else optenv('PWD', '.') + '/' + arg('algorithm')) if arg('algorithm') != '' else (arg('checkpoint_path').rpartition('/')[0] + '/algorithm.yaml' if arg('checkpoint_path') != '' else find('uav_dqn') + '/config/algorithms/improved.yaml'))" doc="derived: algorithm, or algorithm.yaml beside the checkpoint; set it to override both"/>
  <arg name="label" default="$(arg policy)" doc="the policy's name in the report (experiment.py reproduce: the algorithm)"/>
  <arg name="run_token" default="$(anon evaluation)" doc="derived: ties the recorder to this launch (leave as is)"/>

  <include file="$(find uav_dqn)/launch/sim.launch">
    <arg name="ns" value="uav0"/>
    <arg name="world" value="$(arg world)"/>
    <arg name="camera" value="$(arg camera)"/>
    <arg name="actions" value="$(arg actions)"/>
    <arg name="appearance" value="$(arg appearance)"/>
    <arg name="seed" value="$(arg seed)"/>
    <arg name="rviz" value="$(arg rviz)"/>
    <arg name="start_jitter_m" value="$(arg start_jitter_m)"/>
    <arg name="start_jitter_yaw_deg" value="$(arg start_jitter_yaw_deg)"/>
    <arg name="world_order" value="$(arg world_order)"/>
    <arg name="world_block_episodes" value="$(arg world_block_episodes)"/>
    <arg name="clean_depth" value="$(arg clean_depth)"/>
  </include>
  <group ns="uav0">
    <!-- Required: a bad checkpoint ends the launch; after its flights it idles until the report is written. -->
    <node pkg="uav_dqn" type="actor_node" name="actor" output="screen" required="true">
      <param name="policy" value="$(arg policy)"/>
      <param name="checkpoint" value="$(arg checkpoint_path)"/>
      <param name="camera_preset" value="$(arg camera)"/>
      <param name="require_checkpoint" value="true"/>
      <param name="algorithm" value="$(arg algorithm_file)"/>
      <param name="greedy" value="true"/>
      <param name="publish_experience" value="$(arg record_observations)"/>
      <param name="seed" value="$(arg seed)"/>
      <param name="max_episodes" value="$(arg flights)"/>
      <param name="drawn_starts" value="true"/>
      <param name="exit_when_done" value="false"/>
      <param name="distance_cap_m" value="$(arg distance_cap_m)"/>
      <param name="max_episode_steps" value="$(arg max_episode_steps)"/>
      <param name="recorder" value="$(eval '/run_recorder' if str(arg('record')).lower() in ('true', '1') else '')"/>
      <param name="episode_stats_listeners" value="$(eval 1 + arg('listeners'))"/>
    </node>
    <node pkg="uav_dqn" type="flight_report" name="flight_report" output="screen" required="true">
      <param name="flights" value="$(arg flights)"/>
      <param name="label" value="$(arg label)"/>
      <param name="run_dir" value="$(eval (arg('run_dir') if arg('run_dir') == '' or arg('run_dir').startswith('/') else optenv('PWD', '.') + '/' + arg('run_dir')))"/>
      <param name="runs_root" value="$(eval arg('checkpoint_path').rpartition('/')[0] if arg('checkpoint_path') != '' else arg('runs_root'))"/>
      <param name="run_token" value="$(arg run_token)"/>
    </node>
  </group>

  <node if="$(arg record)" pkg="uav_dqn" type="run_recorder" name="run_recorder" output="screen">
    <param name="run_token" value="$(arg run_token)"/>
    <param name="run_dir_param" value="/uav0/flight_report/active_run_dir"/>
    <param name="bag_name" value="flights"/>
    <param name="regex" value="false"/>
    <rosparam param="topics">
      [/uav0/action, /uav0/reward, /uav0/experience, /uav0/episode_stats, /uav0/episode_world, /uav0/odom, /uav0/step_info, /tf, /tf_static]
    </rosparam>
  </node>
</launch>
