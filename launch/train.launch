<!-- Trains a drone to avoid obstacles, end to end over ROS topics, and records the run.
     roslaunch uav_dqn train.launch world:=long_corridor algorithm:=improved agents:=1
     Ends by itself at max_iterations: final checkpoint, bag closed, all nodes exit. -->
<launch>
  <!-- Nothing open to the network (docs/ros.md): the nodes listen on loopback only, or on ROS_IP
       where it names another address; ROS_HOSTNAME alone leaves them as roscpp binds them. -->
  <env if="$(eval optenv('ROS_IP', '') == '' and optenv('ROS_HOSTNAME', '') == '')" name="ROS_IP" value="127.0.0.1"/>
  <env if="$(eval optenv('ROS_IP', '') != '' or optenv('ROS_HOSTNAME', '') == '')" name="LD_PRELOAD"
       value="$(eval find('uav_dqn').rsplit('/', 2)[0] + '/devel/lib/libuav_dqn_loopback.so' + (':' + optenv('LD_PRELOAD', '') if optenv('LD_PRELOAD', '') else ''))"/>
  <env if="$(eval optenv('ROS_IP', '127.0.0.1') != '127.0.0.1')" name="UAV_DQN_BIND_ADDR" value="$(optenv ROS_IP)"/>
  <arg name="world" default="long_corridor" doc="a world or a set of worlds, space-separated: embedded names, FAMILY:SEED or FAMILY:FIRST-LAST (rooms, corridor, hall, office, mixed; random = rooms), .yaml paths, .bt/.ot files (docs/simulator.md, World sets)"/>
  <arg name="algorithm" default="improved" doc="improved | traditional | a YAML path"/>
  <arg name="agents" default="1" doc="sim + reward + actor groups (uav0 .. uavN-1), all feeding one learner"/>
  <arg name="seed" default="0" doc="seeds the learner, the actors' exploration, the starts and the looks"/>
  <arg name="max_iterations" default="150000" doc="env steps over all agents; 0: no limit"/>
  <arg name="max_episode_steps" default="1000" doc="time limit of an episode (a truncation)"/>
  <arg name="camera" default="pedra" doc="camera preset: pedra (the paper's 320x180, resized to 103x103 for the network), small (103x103, faster) or d435 (a RealSense D435's depth through the depth camera model, for network.input depth)"/>
  <arg name="actions" default="pedra" doc="the action grid, a preset in config/actions (pedra: the paper's 5 x 5 of 0.4 m steps); training.yaml records it"/>
  <arg name="randomize_sensor" default="true" doc="a camera with a depth camera model (d435): its noise and holes drawn per episode within the preset's ranges"/>
  <arg name="appearance" default="randomized" doc="config/appearance: randomized (a look per episode) | fixed"/>
  <arg name="record" default="true" doc="record the run's bag (train_N.bag) into the run directory"/>
  <arg name="images_in_bag" default="false" doc="also record uav0's camera, throttled to 1 Hz of sim time"/>
  <arg name="bag_compression" default="lz4" doc="none | lz4 (rosbag's own: fast, about 3x smaller here) | bz2"/>
  <arg name="bag_split_mb" default="1024" doc="split the bag into chunks of about this size (0: one bag); a crash leaves at most the last chunk to reindex"/>
  <arg name="runs_root" default="$(env HOME)/uav_dqn_runs" doc="where run directories go when run_dir is empty"/>
  <arg name="run_dir" default="" doc="where the bag, checkpoint and config go; empty: RUNS_ROOT/TIMESTAMP"/>
  <arg name="resume" default="false" doc="continue from the newest checkpoint (of run_dir, or under runs_root)"/>
  <arg name="torch_threads" default="2" doc="LibTorch threads of the learner"/>
  <arg name="precision" default="" doc="auto | float32 | bfloat16 for the learner and the actors; empty: the algorithm file's (the presets: auto, bfloat16 where the CPU has bfloat16 matrix units)"/>
  <arg name="checkpoint_every_updates" default="1000" doc="the learner checkpoints every this many updates (and at the end)"/>
  <arg name="rviz" default="false" doc="open rviz with rviz/uav_dqn.rviz"/>
  <arg name="curves" default="true" doc="draw the learning curves live into RUN_DIR/learning_curves.png (and .csv) every 20 s (scripts/learning_curves.py)"/>
  <arg name="end_with_learner" default="true" doc="the whole launch ends when the learner does"/>
  <arg name="with_learner" default="true" doc="start the learner and the run's recorder here; false: the agents only, for a learner on another host (docs/ros.md, Several hosts)"/>
  <arg name="with_agents" default="true" doc="start the agents here; false: the learner (and recorder) only, for agents on another host"/>
  <arg name="algorithm_file" default="$(eval arg('algorithm') if '/' in arg('algorithm') else find('uav_dqn') + '/config/algorithms/' + arg('algorithm') + '.yaml')" doc="derived from algorithm (leave as is)"/>
  <arg name="run_token" default="$(anon run)" doc="derived: ties the recorder to this launch (leave as is)"/>

  <param name="/use_sim_time" value="$(eval arg('agents') == 1)"/>

  <include if="$(arg with_agents)" file="$(find uav_dqn)/launch/agent.launch">
    <arg name="count" value="$(arg agents)"/>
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

  <node if="$(arg with_learner)" pkg="uav_dqn" type="learner_node" name="learner" output="screen" required="$(arg end_with_learner)">
    <param name="algorithm" value="$(arg algorithm_file)"/>
    <param name="agents" value="$(arg agents)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="max_iterations" value="$(arg max_iterations)"/>
    <param name="runs_root" value="$(arg runs_root)"/>
    <param name="run_dir" value="$(arg run_dir)"/>
    <param name="resume" value="$(arg resume)"/>
    <param name="torch_threads" value="$(arg torch_threads)"/>
    <param name="precision" value="$(arg precision)"/>
    <param name="training_camera" value="$(arg camera)"/>
    <param name="training_actions" value="$(arg actions)"/>
    <param name="training_appearance" value="$(arg appearance)"/>
    <param name="training_world" value="$(arg world)"/>
    <param name="checkpoint_every_updates" value="$(arg checkpoint_every_updates)"/>
    <param name="run_token" value="$(arg run_token)"/>
  </node>

  <!-- The learning curves while the run goes on (not required: the training goes on without them). -->
  <node if="$(eval arg('curves') and arg('with_learner'))" pkg="uav_dqn" type="learning_curves.py" name="learning_curves"
        output="log"/>

  <!-- The recorder respawns: a new one continues in the next bag (train_N+1), the training goes on.
       Sim, reward, actor and learner are required: one dying ends the launch; resume:=true continues. -->
  <node if="$(eval arg('record') and arg('with_learner'))" pkg="uav_dqn" type="run_recorder" name="run_recorder" output="screen" respawn="true"
        respawn_delay="1">
    <param name="run_token" value="$(arg run_token)"/>
    <param name="compression" value="$(arg bag_compression)"/>
    <param name="split_size_mb" value="$(arg bag_split_mb)"/>
    <param name="run_dir" value="$(arg run_dir)" if="$(eval arg('run_dir') != '' and not arg('resume'))"/>
    <rosparam param="topics" subst_value="true">
      - /uav[0-9]+/(action|reward|experience|episode_stats|episode_world|odom|step_info)
      - /tf
      - /tf_static
      - /learner/train_stats
      - /uav0/camera/rgb/image_throttled
    </rosparam>
  </node>
  <node if="$(eval arg('record') and arg('images_in_bag') and arg('with_agents'))" pkg="topic_tools" type="throttle" name="image_throttle"
        args="messages /uav0/camera/rgb/image_raw 1.0 /uav0/camera/rgb/image_throttled"/>

  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find uav_dqn)/rviz/uav_dqn.rviz"/>
</launch>
