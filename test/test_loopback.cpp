// Nothing open to the network: a training run started the way the scripts start it
// (scripts/ros_env.sh: ROS_IP=127.0.0.1 and the loopback shim preloaded) listens on loopback only,
// master and nodes alike (checked with ss on every process the launch started).
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "common/free_port.h"

namespace fs = std::filesystem;

namespace {

std::string output(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[1024];
  while (p && std::fgets(buf, sizeof buf, p)) out += buf;
  if (p) pclose(p);
  return out;
}

// The process and all its descendants, from /proc.
std::set<int> tree(int root) {
  std::set<int> pids{root};
  for (bool grew = true; grew;) {
    grew = false;
    for (const auto& e : fs::directory_iterator("/proc")) {
      const std::string name = e.path().filename();
      if (name.find_first_not_of("0123456789") != std::string::npos) continue;
      std::ifstream stat(e.path() / "stat");
      std::string s((std::istreambuf_iterator<char>(stat)), {});
      const size_t close = s.rfind(')');
      if (close == std::string::npos) continue;
      std::istringstream rest(s.substr(close + 2));
      char state;
      int ppid = 0;
      rest >> state >> ppid;
      const int pid = std::stoi(name);
      if (pids.count(ppid) && pids.insert(pid).second) grew = true;
    }
  }
  return pids;
}

}  // namespace

TEST(Loopback, ADefaultRunListensOnLoopbackOnly) {
  const int port = uav_dqn::freePort();
  const fs::path dir = fs::temp_directory_path() / ("uav_dqn_loopback_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string pidfile = (dir / "pid").string();
  const std::string cmd = "env -u ROS_HOSTNAME ROS_IP=127.0.0.1 LD_PRELOAD=" + std::string(UAV_DQN_LOOPBACK_SHIM) +
                          " ROS_MASTER_URI=http://localhost:" + std::to_string(port) + " sh -c 'echo $$ > " + pidfile +
                          "; exec roslaunch -p " + std::to_string(port) + " uav_dqn train.launch algorithm:=" +
                          UAV_DQN_SOURCE_DIR + "/test/config/tiny.yaml max_iterations:=0 run_dir:=" +
                          (dir / "run").string() + "' > " + (dir / "launch.log").string() + " 2>&1 &";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  int launch_pid = 0;
  for (int i = 0; i < 100 && launch_pid == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::ifstream(pidfile) >> launch_pid;
  }
  ASSERT_GT(launch_pid, 0) << "roslaunch did not start";

  // Wait until the master and the nodes (rosout, sim, reward, actor, learner, recorder) listen.
  std::set<int> listening_pids;
  std::vector<std::string> exposed, all;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::set<int> pids = tree(launch_pid);
    listening_pids.clear(), exposed.clear(), all.clear();
    std::istringstream ss(output("ss -ltnpH 2>/dev/null"));
    for (std::string line; std::getline(ss, line);) {
      const size_t at = line.find("pid=");
      if (at == std::string::npos || !pids.count(std::stoi(line.substr(at + 4)))) continue;
      std::istringstream f(line);
      std::string state, recvq, sendq, local;
      f >> state >> recvq >> sendq >> local;
      all.push_back(line);
      listening_pids.insert(std::stoi(line.substr(at + 4)));
      if (local.rfind("127.0.0.1:", 0) != 0 && local.rfind("[::1]:", 0) != 0) exposed.push_back(line);
    }
    if (listening_pids.size() >= 7) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  kill(launch_pid, SIGINT);
  for (int i = 0; i < 300 && kill(launch_pid, 0) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (kill(launch_pid, 0) == 0) kill(launch_pid, SIGKILL);

  std::string listing;
  for (const auto& l : all) listing += l + "\n";
  EXPECT_GE(listening_pids.size(), 7u) << "fewer processes listen than the launch starts:\n" << listing;
  EXPECT_TRUE(exposed.empty()) << "listening beyond loopback:\n" << listing;
  fs::remove_all(dir);
}
