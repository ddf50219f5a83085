// Bad launch arguments and rosparams of the nodes, each started on a master of its own: a clear
// error naming the parameter (the node ends), or, for an optional output that cannot be written, an
// error and a node that runs on.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/free_port.h"

namespace fs = std::filesystem;

namespace {

struct Result {
  bool ended;  // before the timeout
  std::string log;
};

// roslaunch of a launch file made of `body` on a free port, for at most timeout_s seconds.
Result launch(const std::string& body, int timeout_s) {
  const int port = uav_dqn::freePort();
  const fs::path dir = fs::temp_directory_path() / ("uav_dqn_params_" + std::to_string(getpid()) + "_" + std::to_string(port));
  fs::create_directories(dir);
  std::ofstream(dir / "case.launch") << "<launch>\n" << body << "\n</launch>\n";
  const std::string cmd = "ROS_MASTER_URI=http://localhost:" + std::to_string(port) + " timeout " +
                          std::to_string(timeout_s) + " roslaunch -p " + std::to_string(port) + " " +
                          (dir / "case.launch").string() + " > " + (dir / "log").string() + " 2>&1";
  const int status = WEXITSTATUS(std::system(cmd.c_str()));
  std::ifstream f(dir / "log");
  std::stringstream ss;
  ss << f.rdbuf();
  fs::remove_all(dir);
  return {status != 124, ss.str()};
}

std::string sim(const std::string& params) {
  return "<param name=\"/use_sim_time\" value=\"true\"/>\n<node ns=\"uav0\" pkg=\"uav_dqn\" type=\"sim_node\" name=\"sim\" "
         "required=\"true\" output=\"screen\">\n<rosparam command=\"load\" file=\"$(find uav_dqn)/config/sim.yaml\"/>\n" +
         params + "\n</node>";
}

}  // namespace

TEST(NodeParams, BadParametersAreClearErrors) {
  struct Case {
    std::string name, body, expect;
  };
  const Case cases[] = {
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
      {"reward thresh of the wrong type",
       "<node ns=\"uav0\" pkg=\"uav_dqn\" type=\"reward_node\" name=\"reward\" required=\"true\" output=\"screen\">"
       "<param name=\"thresh_m\" value=\"far\"/></node>",
       "thresh_m"},
  };
  for (const Case& c : cases) {
    const Result r = launch(c.body, 40);
    EXPECT_TRUE(r.ended) << c.name << ": the node did not end";
    EXPECT_NE(r.log.find(c.expect), std::string::npos) << c.name << ": the error does not say '" << c.expect
                                                         << "':\n" << r.log;
  }
  std::printf("node_params: cases=%zu\n", sizeof(cases) / sizeof(cases[0]));
}

// An optional output that cannot be written is an error, and the sim runs on.
TEST(NodeParams, UnwritableSaveOctomapKeepsTheSimRunning) {
  const Result r = launch(sim("<param name=\"save_octomap\" value=\"/nonexistent/dir/world.ot\"/>"), 25);
  EXPECT_FALSE(r.ended) << "the sim ended:\n" << r.log;
  EXPECT_NE(r.log.find("save_octomap: /nonexistent/dir/world.ot: cannot write"), std::string::npos) << r.log;
  EXPECT_NE(r.log.find("the simulation runs on"), std::string::npos) << r.log;
}
