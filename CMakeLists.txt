cmake_minimum_required(VERSION 3.10)
project(uav_dqn)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
add_compile_options(-Wall -Wextra -Wno-unused-parameter)

find_package(catkin REQUIRED COMPONENTS
  roscpp roslib rosbag std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs visualization_msgs rosgraph_msgs
  tf2 tf2_ros tf2_msgs image_transport message_filters message_generation)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(cv_bridge REQUIRED)  # depth images into cv::Mat (uav_dqn_params' depth_image.cpp only)
find_package(octomap REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Bullet REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Torch REQUIRED)

add_message_files(FILES
  Action.msg StepInfo.msg StepReward.msg Experience.msg EpisodeStats.msg TrainStats.msg PolicyWeights.msg ReplayStep.msg EpisodeWorld.msg)
add_service_files(FILES ResetEpisode.srv)
generate_messages(DEPENDENCIES std_msgs geometry_msgs sensor_msgs)

# The cores are libraries of this package only (their headers live beside their sources in src/).
catkin_package(
  CATKIN_DEPENDS roscpp roslib rosbag std_msgs std_srvs geometry_msgs sensor_msgs nav_msgs visualization_msgs rosgraph_msgs
    tf2_ros image_transport message_filters message_runtime)

add_definitions(-DUAV_DQN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
include_directories(src ${catkin_INCLUDE_DIRS} ${OpenCV_INCLUDE_DIRS} ${OCTOMAP_INCLUDE_DIRS} ${BULLET_INCLUDE_DIRS} ${EIGEN3_INCLUDE_DIR})

# ---- ROS-free cores ----------------------------------------------------------------------------
add_library(uav_dqn_sim
  src/sim/world.cpp src/sim/voxelize.cpp src/sim/scan.cpp src/sim/generator.cpp src/sim/families.cpp src/sim/world_set.cpp src/sim/voxel_mesh.cpp src/sim/appearance.cpp src/sim/renderer.cpp src/sim/collision.cpp
  src/sim/action_model.cpp src/sim/simulator.cpp src/sim/depth_sensor.cpp src/sim/camera_preset.cpp src/sim/reach_planner.cpp src/sim/vehicle.cpp)
target_link_libraries(uav_dqn_sim uav_dqn_reward ${OCTOMAP_LIBRARIES} embree ${BULLET_LIBRARIES} yaml-cpp)

add_library(uav_dqn_reward src/reward/reward.cpp)

# The acting policy (learner/policy.h: the network, its configuration and weight files), which the
# actor, the deploy node, the evaluation and the tools use; the learner trains on top of it.
add_library(uav_dqn_policy src/learner/config.cpp src/learner/network.cpp src/learner/lstm.cpp src/learner/policy.cpp)
target_link_libraries(uav_dqn_policy ${TORCH_LIBRARIES} yaml-cpp)
# The LSTM's gate loops vectorise only when a comparison may not trap (no code here reads the
# floating-point exception flags).
set_source_files_properties(src/learner/lstm.cpp PROPERTIES COMPILE_OPTIONS -fno-trapping-math)
add_library(uav_dqn_learner
  src/learner/sum_tree.cpp src/learner/replay.cpp src/learner/dqn.cpp src/learner/progress.cpp src/learner/adam.cpp
  src/learner/checkpoint_file.cpp)
target_link_libraries(uav_dqn_learner uav_dqn_policy ${TORCH_LIBRARIES} yaml-cpp)
# Adam's loop vectorises only where sqrt need not set errno (nothing reads it).
set_source_files_properties(src/learner/adam.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)

add_library(uav_dqn_evaluation src/evaluation/metrics.cpp src/evaluation/plot.cpp)
target_link_libraries(uav_dqn_evaluation ${OpenCV_LIBRARIES})

add_library(uav_dqn_policy_replay src/evaluation/policy_replay.cpp)
target_link_libraries(uav_dqn_policy_replay uav_dqn_policy)

add_library(uav_dqn_actor src/actor/episode.cpp src/actor/reference_policy.cpp)
target_link_libraries(uav_dqn_actor ${OpenCV_LIBRARIES})
add_library(uav_dqn_actor_core src/actor/actor_core.cpp)
target_link_libraries(uav_dqn_actor_core uav_dqn_actor uav_dqn_policy)

# ---- ROS wrappers and nodes --------------------------------------------------------------------
# One wrapper library per part, so that only the actor and the learner load LibTorch.
add_library(uav_dqn_params src/common/params.cpp src/common/connections.cpp src/common/depth_image.cpp)  # the ROS helpers
target_include_directories(uav_dqn_params SYSTEM PRIVATE ${cv_bridge_INCLUDE_DIRS})
target_link_libraries(uav_dqn_params ${cv_bridge_LIBRARIES} ${catkin_LIBRARIES})
add_library(uav_dqn_reward_ros src/reward/reward_ros.cpp src/reward/reward_params.cpp)
target_link_libraries(uav_dqn_reward_ros uav_dqn_reward uav_dqn_params ${catkin_LIBRARIES})
add_library(uav_dqn_sim_ros src/sim/sim_ros.cpp src/sim/markers.cpp)
target_link_libraries(uav_dqn_sim_ros uav_dqn_sim uav_dqn_reward_ros uav_dqn_params ${catkin_LIBRARIES})
add_library(uav_dqn_evaluation_ros src/evaluation/listeners.cpp)  # what an evaluation waits for before it flies
target_link_libraries(uav_dqn_evaluation_ros uav_dqn_params ${catkin_LIBRARIES})
add_library(uav_dqn_actor_ros src/actor/actor_ros.cpp)
target_link_libraries(uav_dqn_actor_ros uav_dqn_actor_core uav_dqn_evaluation_ros uav_dqn_params ${catkin_LIBRARIES})
add_library(uav_dqn_learner_ros src/learner/learner_ros.cpp)
target_link_libraries(uav_dqn_learner_ros uav_dqn_learner uav_dqn_params ${catkin_LIBRARIES})
foreach(lib uav_dqn_params uav_dqn_sim_ros uav_dqn_reward_ros uav_dqn_actor_ros uav_dqn_learner_ros)
  add_dependencies(${lib} ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})
endforeach()

add_executable(sim_node src/sim/sim_node.cpp)
add_executable(reward_node src/reward/reward_node.cpp)
add_executable(actor_node src/actor/actor_node.cpp)
add_executable(learner_node src/learner/learner_node.cpp)
add_executable(scripted_actor src/tools/scripted_actor.cpp)
add_executable(run_recorder src/tools/run_recorder.cpp)
add_executable(world_tool src/tools/world_tool.cpp)
# LD_PRELOAD shim: every listening socket on loopback (scripts/ros_env.sh).
add_library(uav_dqn_loopback SHARED src/tools/loopback_bind.c)
target_link_libraries(uav_dqn_loopback dl)
add_executable(export_policy src/tools/export_policy.cpp)
add_executable(bag_eval src/evaluation/bag_eval.cpp)
add_executable(flight_report src/evaluation/flight_report.cpp)
add_executable(flight_steps src/evaluation/flight_steps.cpp)
target_link_libraries(flight_steps uav_dqn_evaluation uav_dqn_sim ${catkin_LIBRARIES})
add_dependencies(flight_steps ${${PROJECT_NAME}_EXPORTED_TARGETS})
target_link_libraries(flight_report uav_dqn_evaluation uav_dqn_params)
add_executable(replay_node src/evaluation/replay_node.cpp)
target_link_libraries(replay_node uav_dqn_policy_replay uav_dqn_params)
target_link_libraries(bag_eval uav_dqn_evaluation ${catkin_LIBRARIES})
add_dependencies(bag_eval ${${PROJECT_NAME}_EXPORTED_TARGETS})
target_link_libraries(sim_node uav_dqn_sim_ros)
target_link_libraries(reward_node uav_dqn_reward_ros)
target_link_libraries(actor_node uav_dqn_actor_ros)
target_link_libraries(learner_node uav_dqn_learner_ros)
target_link_libraries(scripted_actor uav_dqn_params)
target_link_libraries(run_recorder uav_dqn_params)
foreach(node sim_node reward_node actor_node learner_node scripted_actor run_recorder flight_report replay_node)
  target_link_libraries(${node} ${catkin_LIBRARIES})
  add_dependencies(${node} ${${PROJECT_NAME}_EXPORTED_TARGETS} ${catkin_EXPORTED_TARGETS})
endforeach()
target_link_libraries(world_tool uav_dqn_sim uav_dqn_evaluation ${OpenCV_LIBRARIES})
# policy_node: a trained policy flying from a live camera (deploy.launch).
add_library(uav_dqn_deploy src/deploy/setpoint.cpp)
target_link_libraries(uav_dqn_deploy uav_dqn_sim)
add_executable(policy_node src/deploy/policy_node.cpp)
target_link_libraries(policy_node uav_dqn_deploy uav_dqn_actor uav_dqn_policy uav_dqn_reward_ros uav_dqn_params ${catkin_LIBRARIES})
add_dependencies(policy_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
target_link_libraries(export_policy uav_dqn_policy)

# ---- Benchmarks (print figures; not tests) ------------------------------------------------------
add_executable(render_bench bench/render_bench.cpp)
target_link_libraries(render_bench uav_dqn_sim)
add_executable(learner_bench bench/learner_bench.cpp)
target_link_libraries(learner_bench uav_dqn_learner)
add_executable(deploy_latency bench/deploy_latency.cpp)
target_link_libraries(deploy_latency ${catkin_LIBRARIES})
add_dependencies(deploy_latency ${${PROJECT_NAME}_EXPORTED_TARGETS})
add_executable(pipeline_bench bench/pipeline_bench.cpp)
target_link_libraries(pipeline_bench uav_dqn_sim uav_dqn_reward uav_dqn_actor_core uav_dqn_learner uav_dqn_evaluation ${catkin_LIBRARIES})
add_dependencies(pipeline_bench ${${PROJECT_NAME}_EXPORTED_TARGETS})

# ---- Install -----------------------------------------------------------------------------------
install(TARGETS uav_dqn_sim uav_dqn_reward uav_dqn_policy uav_dqn_learner uav_dqn_actor uav_dqn_actor_core uav_dqn_evaluation uav_dqn_policy_replay uav_dqn_params uav_dqn_sim_ros
  uav_dqn_reward_ros uav_dqn_evaluation_ros uav_dqn_actor_ros uav_dqn_learner_ros uav_dqn_loopback uav_dqn_deploy
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION})
install(TARGETS sim_node reward_node scripted_actor actor_node learner_node run_recorder world_tool export_policy bag_eval flight_report flight_steps
  replay_node policy_node render_bench
  learner_bench pipeline_bench deploy_latency
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(DIRECTORY launch config rviz bench DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION})
catkin_install_python(PROGRAMS scripts/rviz_screenshot.py scripts/free_port.py scripts/closed_loop_flights.py scripts/compare_flights.py
  scripts/flight_ends.py scripts/learning_curves.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})
install(FILES scripts/xvfb.py DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION})

# ---- Tests -------------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  find_package(rostest REQUIRED)
  # Core unit tests (no roscore): gtest with its main.
  function(uav_dqn_core_test name library)
    catkin_add_gtest(${name} test/${name}.cpp)
    target_link_libraries(${name} ${library} gtest_main)
  endfunction()
  uav_dqn_core_test(test_world uav_dqn_sim)
  uav_dqn_core_test(test_world_set uav_dqn_sim)
  uav_dqn_core_test(test_markers uav_dqn_sim_ros)
  uav_dqn_core_test(test_render uav_dqn_sim)
  uav_dqn_core_test(test_depth_sensor uav_dqn_sim)
  uav_dqn_core_test(test_reach_planner uav_dqn_sim)
  catkin_add_gtest(test_scripts test/test_scripts.cpp)
  target_link_libraries(test_scripts gtest_main)
  uav_dqn_core_test(test_collision uav_dqn_sim)
  uav_dqn_core_test(test_vehicle uav_dqn_sim)
  uav_dqn_core_test(test_reward uav_dqn_reward)
  uav_dqn_core_test(test_replay uav_dqn_learner)
  # test_learner's learning cases take minutes of one core each: two runs of the one binary, the
  # memory task and the rest (about equal). `make test_learner_parts` runs both side by side with
  # -j2 (scripts/run_tests.sh does): one make goal, as CMake's top-level Makefile builds the goals
  # of a command line one after the other.
  catkin_add_executable_with_gtest(test_learner test/test_learner.cpp EXCLUDE_FROM_ALL)
  target_link_libraries(test_learner uav_dqn_learner gtest_main)
  add_dependencies(tests test_learner)
  add_custom_target(test_learner_parts)
  foreach(part memory rest)
    set(filter "*MemoryTask*")
    if(part STREQUAL "rest")
      set(filter "-${filter}")
    endif()
    catkin_run_tests_target("gtest" test_learner_${part} gtest-test_learner_${part}.xml DEPENDENCIES test_learner
      COMMAND "$<TARGET_FILE:test_learner> '--gtest_filter=${filter}' --gtest_output=xml:${CATKIN_TEST_RESULTS_DIR}/${PROJECT_NAME}/gtest-test_learner_${part}.xml")
    add_dependencies(test_learner_parts run_tests_${PROJECT_NAME}_gtest_test_learner_${part})
  endforeach()
  uav_dqn_core_test(test_actor uav_dqn_actor)
  target_link_libraries(test_actor uav_dqn_deploy)
  # The training-data path: the actor's core and the nodes' message conversions, without a master.
  uav_dqn_core_test(test_data_path uav_dqn_actor_ros)
  target_link_libraries(test_data_path uav_dqn_learner_ros)
  add_dependencies(test_data_path ${${PROJECT_NAME}_EXPORTED_TARGETS})
  uav_dqn_core_test(test_bag_eval uav_dqn_evaluation)
  target_link_libraries(test_bag_eval ${catkin_LIBRARIES})
  add_dependencies(test_bag_eval bag_eval flight_steps world_tool ${${PROJECT_NAME}_EXPORTED_TARGETS})
  target_compile_definitions(test_bag_eval PRIVATE UAV_DQN_BAG_EVAL="$<TARGET_FILE:bag_eval>"
    UAV_DQN_FLIGHT_STEPS="$<TARGET_FILE:flight_steps>" UAV_DQN_WORLD_TOOL="$<TARGET_FILE:world_tool>")
  uav_dqn_core_test(test_metrics uav_dqn_policy_replay)
  target_link_libraries(test_metrics uav_dqn_evaluation uav_dqn_learner)
  catkin_add_gtest(test_fault_bench test/test_fault_bench.cpp)
  target_link_libraries(test_fault_bench gtest_main)
  add_dependencies(test_fault_bench uav_dqn_loopback sim_node reward_node actor_node learner_node run_recorder)
  catkin_add_gtest(test_node_params test/test_node_params.cpp)
  target_link_libraries(test_node_params gtest_main)
  add_dependencies(test_node_params sim_node reward_node policy_node actor_node)
  catkin_add_gtest(test_wall_throttle test/test_wall_throttle.cpp)
  target_link_libraries(test_wall_throttle ${catkin_LIBRARIES} gtest_main)
  catkin_add_gtest(test_package test/test_package.cpp)
  target_link_libraries(test_package gtest_main)
  catkin_add_gtest(test_loopback test/test_loopback.cpp)
  target_link_libraries(test_loopback gtest_main)
  add_dependencies(test_loopback uav_dqn_loopback sim_node reward_node actor_node learner_node run_recorder)
  target_compile_definitions(test_loopback PRIVATE UAV_DQN_LOOPBACK_SHIM="$<TARGET_FILE:uav_dqn_loopback>")
  # Bad input, table-driven, across the cores and the nodes' checks (no master).
  uav_dqn_core_test(test_bad_input uav_dqn_actor_ros)
  target_link_libraries(test_bad_input uav_dqn_reward_ros uav_dqn_learner uav_dqn_sim ${catkin_LIBRARIES})
  add_dependencies(test_bad_input bag_eval ${${PROJECT_NAME}_EXPORTED_TARGETS})
  target_compile_definitions(test_bad_input PRIVATE UAV_DQN_BAG_EVAL="$<TARGET_FILE:bag_eval>")

  catkin_add_gtest(test_training test/test_training.cpp)
  target_link_libraries(test_training ${catkin_LIBRARIES} gtest_main)
  add_dependencies(test_training sim_node reward_node actor_node learner_node run_recorder bag_eval flight_report flight_steps uav_dqn_loopback
    ${${PROJECT_NAME}_EXPORTED_TARGETS})

  catkin_add_gtest(test_evaluation test/test_evaluation.cpp)
  target_link_libraries(test_evaluation uav_dqn_learner uav_dqn_evaluation_ros ${catkin_LIBRARIES} gtest_main)
  add_dependencies(test_evaluation sim_node reward_node actor_node learner_node flight_report replay_node run_recorder world_tool bag_eval uav_dqn_loopback
    ${${PROJECT_NAME}_EXPORTED_TARGETS})

  # evaluate.launch in a rostest, with a tiny untrained checkpoint written at build time.
  add_executable(make_test_checkpoint test/make_test_checkpoint.cpp)
  target_link_libraries(make_test_checkpoint uav_dqn_learner)
  # An untrained checkpoint of test/config/NAME.yaml in the build tree, NAME_run/checkpoint.pt
  # (target NAME_checkpoint); RUN_VAR names that run directory.
  function(uav_dqn_tiny_checkpoint name run_var)
    set(run ${CMAKE_CURRENT_BINARY_DIR}/${name}_run)
    set(${run_var} ${run} PARENT_SCOPE)
    add_custom_command(OUTPUT ${run}/checkpoint.pt
      COMMAND make_test_checkpoint ${PROJECT_SOURCE_DIR}/test/config/${name}.yaml ${run}
      DEPENDS make_test_checkpoint ${PROJECT_SOURCE_DIR}/test/config/${name}.yaml)
    add_custom_target(${name}_checkpoint DEPENDS ${run}/checkpoint.pt)
  endfunction()
  uav_dqn_tiny_checkpoint(tiny TINY_RUN)
  # (add_rostest_gtest takes no launch ARGS: its parts by hand.)
  add_executable(test_evaluate_live EXCLUDE_FROM_ALL test/test_evaluate_live.cpp)
  target_link_libraries(test_evaluate_live ${GTEST_LIBRARIES} ${catkin_LIBRARIES})
  add_dependencies(tests test_evaluate_live)
  add_rostest(test/evaluate.test ARGS checkpoint:=${TINY_RUN}/checkpoint.pt run_dir:=${TINY_RUN}/flights_rostest
    DEPENDENCIES test_evaluate_live)
  add_dependencies(test_evaluate_live tiny_checkpoint tiny_depth_checkpoint sim_node reward_node actor_node flight_report
    ${${PROJECT_NAME}_EXPORTED_TARGETS})

  # policy_node in a rostest, with the same tiny checkpoint.
  add_executable(test_deploy EXCLUDE_FROM_ALL test/test_deploy.cpp)
  target_link_libraries(test_deploy ${GTEST_LIBRARIES} ${catkin_LIBRARIES})
  add_dependencies(tests test_deploy)
  add_rostest(test/deploy.test ARGS checkpoint:=${TINY_RUN}/checkpoint.pt DEPENDENCIES test_deploy)
  # ... and a tiny policy that sees depth (network.input depth), flying on depth images alone.
  uav_dqn_tiny_checkpoint(tiny_depth TINY_DEPTH_RUN)
  add_rostest(test/deploy_depth.test ARGS checkpoint:=${TINY_DEPTH_RUN}/checkpoint.pt DEPENDENCIES test_deploy)
  # ... and one that also sees the depth's valid channel (network.depth_valid_channel).
  uav_dqn_tiny_checkpoint(tiny_depth_valid TINY_DEPTH_VALID_RUN)
  add_rostest(test/deploy_depth_valid.test ARGS checkpoint:=${TINY_DEPTH_VALID_RUN}/checkpoint.pt DEPENDENCIES test_deploy)
  add_rostest(test/deploy_local.test ARGS checkpoint:=${TINY_RUN}/checkpoint.pt DEPENDENCIES test_deploy)
  add_rostest(test/deploy_fov.test ARGS checkpoint:=${TINY_RUN}/checkpoint.pt DEPENDENCIES test_deploy)
  add_rostest(test/evaluate_depth.test ARGS checkpoint:=${TINY_DEPTH_RUN}/checkpoint.pt
    run_dir:=${TINY_DEPTH_RUN}/flights_rostest DEPENDENCIES test_evaluate_live)
  add_dependencies(test_deploy tiny_checkpoint tiny_depth_checkpoint tiny_depth_valid_checkpoint policy_node ${${PROJECT_NAME}_EXPORTED_TARGETS})

  add_rostest_gtest(test_closed_loop test/closed_loop.test test/test_closed_loop.cpp)
  target_link_libraries(test_closed_loop ${catkin_LIBRARIES})
  add_dependencies(test_closed_loop sim_node reward_node policy_node ${${PROJECT_NAME}_EXPORTED_TARGETS})

  add_rostest_gtest(test_camera_latency test/camera_latency.test test/test_camera_latency.cpp)
  target_link_libraries(test_camera_latency ${catkin_LIBRARIES})
  add_dependencies(test_camera_latency sim_node ${${PROJECT_NAME}_EXPORTED_TARGETS})

  add_rostest_gtest(test_sync_setpoints test/sync_setpoints.test test/test_sync_setpoints.cpp)
  target_link_libraries(test_sync_setpoints ${catkin_LIBRARIES})
  add_dependencies(test_sync_setpoints sim_node ${${PROJECT_NAME}_EXPORTED_TARGETS})

  add_rostest_gtest(test_train_live test/train_live.test test/test_train_live.cpp)
  target_link_libraries(test_train_live ${catkin_LIBRARIES})
  add_dependencies(test_train_live sim_node reward_node actor_node learner_node ${${PROJECT_NAME}_EXPORTED_TARGETS})

  add_rostest_gtest(test_sim_pipeline test/sim_pipeline.test test/test_sim_pipeline.cpp)
  target_link_libraries(test_sim_pipeline ${catkin_LIBRARIES})
  add_dependencies(test_sim_pipeline sim_node reward_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  add_rostest_gtest(test_world_switch test/world_switch.test test/test_world_switch.cpp)
  target_link_libraries(test_world_switch ${catkin_LIBRARIES})
  add_dependencies(test_world_switch sim_node reward_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  add_rostest_gtest(test_flight_report test/flight_report.test test/test_flight_report.cpp)
  target_link_libraries(test_flight_report ${catkin_LIBRARIES})
  add_dependencies(test_flight_report flight_report ${${PROJECT_NAME}_EXPORTED_TARGETS})
  add_rostest_gtest(test_reward_node test/reward_node.test test/test_reward_node.cpp)
  target_link_libraries(test_reward_node ${catkin_LIBRARIES})
  add_dependencies(test_reward_node reward_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  add_rostest(test/rviz_view.test DEPENDENCIES sim_node reward_node)  # rviz on a virtual display (Xvfb)
  add_rostest(test/learning_curves.test)  # scripts/learning_curves.py from published episodes
  add_rostest_gtest(test_connections test/connections.test test/test_connections.cpp)
  target_link_libraries(test_connections uav_dqn_params ${catkin_LIBRARIES})
  add_dependencies(test_connections run_recorder ${${PROJECT_NAME}_EXPORTED_TARGETS})
  target_compile_definitions(test_connections PRIVATE UAV_DQN_RUN_RECORDER="$<TARGET_FILE:run_recorder>")
  add_rostest_gtest(test_two_agents test/two_agents.test test/test_two_agents.cpp)
  target_link_libraries(test_two_agents ${catkin_LIBRARIES})
  add_dependencies(test_two_agents sim_node reward_node actor_node learner_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
  add_rostest_gtest(test_first_weights test/first_weights.test test/test_first_weights.cpp)
  target_link_libraries(test_first_weights uav_dqn_learner_ros ${catkin_LIBRARIES})
  add_dependencies(test_first_weights sim_node reward_node actor_node ${${PROJECT_NAME}_EXPORTED_TARGETS})
endif()
