// Bad launch arguments and rosparams of the nodes, each started on a master of its own (as many at a
// time as there are cores): a clear error naming the parameter (the node ends), or, for an optional
// output that cannot be written, an error and a node that runs on.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "file_text.h"
#include "roslaunch.h"

namespace fs = std::filesystem;

namespace {

// A launch file made of `body`, in a folder of its own.
fs::path launchFile(const std::string& body) {
  static int n = 0;
  const fs::path dir = fs::temp_directory_path() / ("uav_dqn_params_" + std::to_string(getpid()) + "_" + std::to_string(n++));
  fs::create_directories(dir);
  std::ofstream(dir / "case.launch") << "<launch>\n" << body << "\n</launch>\n";
  return dir / "case.launch";
}

std::string sim(const std::string& params) {
  return "<param name=\"/use_sim_time\" value=\"true\"/>\n<node ns=\"uav0\" pkg=\"uav_dqn\" type=\"sim_node\" name=\"sim\" "
         "required=\"true\" output=\"screen\">\n<rosparam command=\"load\" file=\"$(find uav_dqn)/config/sim.yaml\"/>\n" +
         params + "\n</node>";
}

}  // namespace

TEST(NodeParams, BadParametersAreClearErrors) {
  struct BadParameter {
    std::string name, body, expect;
  };
  // A policy trained with another action grid (its training.yaml says so): the corridor policy's
  // files linked into a folder of its own.
  const fs::path wide = launchFile("").parent_path();
  const fs::path shipped = fs::path(UAV_DQN_SOURCE_DIR) / "results/corridor_policy";
  fs::create_symlink(shipped / "policy.pt", wide / "policy.pt");
  fs::create_symlink(shipped / "algorithm.yaml", wide / "algorithm.yaml");
  std::ofstream(wide / "training.yaml") << "camera: 'pedra'\nactions: 'wide_yaw'\n";
  const std::string wide_policy = (wide / "policy.pt").string();
  const std::string wrong_grid = "was trained with actions:=wide_yaw and would fly with actions:=pedra";
  const std::vector<BadParameter> cases = {
      {"empty world_frame", sim("<param name=\"world_frame\" value=\"\"/>"), "world_frame must be a frame name"},
      {"unknown markers kind", sim("<param name=\"markers\" value=\"spheres\"/>"), "markers must be faces or voxels"},
      {"wall clock on sim time", sim("<param name=\"clock\" value=\"wall\"/>"), "set it false"},
      {"unknown clock", sim("<param name=\"clock\" value=\"gps\"/>"), "clock must be sim or wall"},
      {"NaN step length", sim("<param name=\"actions/step_length_m\" value=\"nan\"/>"), "step_length_m"},
      {"negative body radius", sim("<param name=\"body_radius_m\" value=\"-0.2\"/>"), "body_radius_m"},
      {"camera offset outside the body", sim("<rosparam param=\"camera_offset_m\">[0.5, 0, 0]</rosparam>"),
       "inside the body sphere"},
      {"unknown world", sim("<param name=\"world\" value=\"atlantis\"/>"), "atlantis"},
      {"unknown_space of a scan", sim("<param name=\"unknown_space\" value=\"maybe\"/>"), "unknown_space must be"},
      {"reward thresh beyond the camera's range",
       "<group ns=\"uav0\"><param name=\"sim/camera/max_range_m\" value=\"15.0\"/>\n"
       "<node pkg=\"uav_dqn\" type=\"reward_node\" name=\"reward\" required=\"true\" output=\"screen\">"
       "<param name=\"thresh_m\" value=\"20.0\"/></node></group>",
       "exceeds the sim's camera range"},
      {"reward window fraction above 1",
       "<node ns=\"uav0\" pkg=\"uav_dqn\" type=\"reward_node\" name=\"reward\" required=\"true\" output=\"screen\">"
       "<param name=\"window_width_fraction\" value=\"1.5\"/></node>",
       "window_width_fraction"},
      {"a network whose actions are not the sim's grid",
       "<group ns=\"uav0\"><rosparam param=\"sim/actions/climb_angles_deg\">[0.0]</rosparam>"
       "<rosparam param=\"sim/actions/yaw_angles_deg\">[-10.0, 0.0, 10.0]</rosparam>\n"
       "<node pkg=\"uav_dqn\" type=\"actor_node\" name=\"actor\" required=\"true\" output=\"screen\">"
       "<param name=\"algorithm\" value=\"$(find uav_dqn)/test/config/tiny.yaml\"/></node></group>",
       "does not give the algorithm's 25 actions"},
      {"an unknown precision for the actor",
       "<node ns=\"uav0\" pkg=\"uav_dqn\" type=\"actor_node\" name=\"actor\" required=\"true\" output=\"screen\">"
       "<param name=\"algorithm\" value=\"$(find uav_dqn)/test/config/tiny.yaml\"/>"
       "<param name=\"precision\" value=\"float16\"/></node>",
       "precision must be auto, float32 or bfloat16 (or empty: the algorithm file's), got 'float16'"},
      {"an unknown precision for the learner",
       "<node pkg=\"uav_dqn\" type=\"learner_node\" name=\"learner\" required=\"true\" output=\"screen\">"
       "<param name=\"algorithm\" value=\"$(find uav_dqn)/test/config/tiny.yaml\"/>"
       "<param name=\"precision\" value=\"half\"/></node>",
       "got 'half'"},
      {"policy_node flying a policy with another action grid",
       "<include file=\"$(find uav_dqn)/launch/deploy.launch\"><arg name=\"checkpoint\" value=\"" + wide_policy +
           "\"/></include>",
       wrong_grid},
      {"an evaluation flying a policy with another action grid",
       "<group ns=\"uav0\"><rosparam command=\"load\" file=\"$(find uav_dqn)/config/actions/pedra.yaml\" ns=\"sim\"/>\n"
       "<node pkg=\"uav_dqn\" type=\"actor_node\" name=\"actor\" required=\"true\" output=\"screen\">"
       "<param name=\"checkpoint\" value=\"" + wide_policy + "\"/><param name=\"algorithm\" value=\"" +
           (wide / "algorithm.yaml").string() + "\"/><param name=\"greedy\" value=\"true\"/></node></group>",
       wrong_grid},
      {"reward thresh of the wrong type",
       "<node ns=\"uav0\" pkg=\"uav_dqn\" type=\"reward_node\" name=\"reward\" required=\"true\" output=\"screen\">"
       "<param name=\"thresh_m\" value=\"far\"/></node>",
       "thresh_m"},
  };
  std::vector<std::string> files;
  for (const BadParameter& c : cases) files.push_back(launchFile(c.body).string());
  const std::vector<LaunchResult> results = roslaunchAll(files, 40);
  for (const std::string& f : files) fs::remove_all(fs::path(f).parent_path());
  fs::remove_all(wide);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    EXPECT_NE(results[i].status, 124) << cases[i].name << ": the node did not end";
    EXPECT_NE(results[i].log.find(cases[i].expect), std::string::npos)
        << cases[i].name << ": the error does not say '" << cases[i].expect << "':\n" << results[i].log;
  }
  std::printf("node_params: cases=%zu\n", cases.size());
}

// One owner per parameter: a changed config/reward.yaml (the launch files' reward_config) reaches
// the reward node, the sim's start check and policy_node's depth stop; the camera preset's field
// of view reaches the gap rule (it read a key nobody set, and always flew 80 degrees), and the
// action preset (actions:=) the sim. Both
// launches side by side, each on a master of its own.
TEST(NodeParams, TheConfigFilesReachEveryConsumer) {
  const fs::path dir = launchFile("").parent_path();
  std::ofstream(dir / "reward.yaml") << "thresh_m: 12.5\ntrim_fraction: 0.2\ncrash_threshold: 0.125\n"
                                        "window_width_fraction: 0.4\nwindow_height_fraction: 0.3\n";
  const std::string file = (dir / "reward.yaml").string();
  const fs::path reward = launchFile(
      "<include file=\"$(find uav_dqn)/launch/sim.launch\"><arg name=\"reward_config\" value=\"" + file + "\"/></include>\n"
      "<include file=\"$(find uav_dqn)/launch/deploy.launch\">"
      "<arg name=\"checkpoint\" value=\"$(find uav_dqn)/results/corridor_policy/policy.pt\"/>"
      "<arg name=\"depth\" value=\"/uav0/camera/depth/image_raw\"/><arg name=\"image\" value=\"/uav0/camera/rgb/image_raw\"/>"
      "<arg name=\"reward_config\" value=\"" + file + "\"/></include>");
  const fs::path camera = launchFile(
      "<include file=\"$(find uav_dqn)/launch/sim.launch\"><arg name=\"camera\" value=\"d435\"/>"
      "<arg name=\"actions\" value=\"wide_yaw\"/></include>\n"
      "<node ns=\"uav0\" pkg=\"uav_dqn\" type=\"actor_node\" name=\"actor\" output=\"screen\">"
      "<param name=\"policy\" value=\"gap\"/><param name=\"algorithm\" value=\"$(find uav_dqn)/config/algorithms/improved.yaml\"/>"
      "<param name=\"greedy\" value=\"true\"/></node>");
  const std::vector<LaunchResult> r = roslaunchAll({reward.string(), camera.string()}, 25);
  for (const fs::path& d : {dir, reward.parent_path(), camera.parent_path()}) fs::remove_all(d);
  for (const char* line : {"reward: thresh 12.50 m, central window 0.40 x 0.30 of the image, lambda 0.200, crash below 0.125",
                           "sim: start check with the reward's window 0.40 x 0.30, thresh 12.50 m, lambda 0.200, crash below 0.1250",
                           "policy_node: depth stop with the reward's window 0.40 x 0.30, thresh 12.50 m, lambda 0.200, crash below 0.1250"})
    EXPECT_NE(r[0].log.find(line), std::string::npos) << "not in the log: " << line << "\n" << r[0].log;
  EXPECT_NE(r[1].log.find("camera 424x240"), std::string::npos) << r[1].log;
  EXPECT_NE(r[1].log.find("the gap rule on a 87.0 degree field of view"), std::string::npos) << r[1].log;
  EXPECT_NE(r[1].log.find("sim: action grid 'wide_yaw': climb [-12.0, -6.0, 0.0, 6.0, 12.0] x yaw [-42.6, -21.3, 0.0, "
                          "21.3, 42.6] deg, steps of 0.40 m"),
            std::string::npos)
      << r[1].log;
}

// An optional output that cannot be written is an error, and the sim runs on: once the error is
// in the log, the sim must still be running a few seconds later (then it is stopped with SIGINT).
TEST(NodeParams, UnwritableSaveOctomapKeepsTheSimRunning) {
  const fs::path file = launchFile(sim("<param name=\"save_octomap\" value=\"/nonexistent/dir/world.ot\"/>"));
  const fs::path log = file.parent_path() / "log";
  const std::string cmd = roslaunchCommand(file.string(), uav_dqn::freePort(), 120, log);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  int status = 0;
  bool ended = false, reported = false;
  while (!ended && !reported && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    ended = waitpid(pid, &status, WNOHANG) == pid;
    reported = fileText(log).find("the simulation runs on") != std::string::npos;
  }
  if (reported && !ended) {
    std::this_thread::sleep_for(std::chrono::seconds(3));
    ended = waitpid(pid, &status, WNOHANG) == pid;
  }
  if (!ended) {
    kill(pid, SIGINT);  // timeout passes it on to roslaunch, which stops its nodes
    waitpid(pid, &status, 0);
  }
  const std::string out = fileText(log);
  fs::remove_all(file.parent_path());
  EXPECT_TRUE(reported) << "no 'the simulation runs on' within 90 s:\n" << out;
  EXPECT_FALSE(ended) << "the sim ended:\n" << out;
  EXPECT_NE(out.find("save_octomap: /nonexistent/dir/world.ot: cannot write"), std::string::npos) << out;
}
