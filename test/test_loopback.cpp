// Nothing open to the network: a training run started the way the scripts start it
// (scripts/ros_env.sh: ROS_IP=127.0.0.1 and the loopback shim preloaded) listens on loopback only,
// master and nodes alike (checked with ss on every process the launch started); and the masters' ports
// are drawn where nothing else takes them.
#include <gtest/gtest.h>

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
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

// What the processes of a launch listen on: started by `cmd` (a shell command that writes its pid
// to `pidfile` and execs roslaunch), polled until at least `nodes` of the package's node
// executables (sim_node, reward_node, actor_node, ... , or any process when `only_nodes` is false)
// listen, then interrupted.
struct Listening {
  std::set<int> pids;                       // the processes counted that listen
  std::vector<std::string> exposed, lines;  // ss lines: beyond loopback, and all of them
  std::string listing() const {
    std::string out;
    for (const auto& l : lines) out += l + "\n";
    return out;
  }
};

Listening listenOf(const std::string& cmd, const std::string& pidfile, size_t nodes, bool only_nodes) {
  Listening seen;
  if (std::system(cmd.c_str()) != 0) return seen;
  int launch_pid = 0;
  for (int i = 0; i < 100 && launch_pid == 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::ifstream(pidfile) >> launch_pid;
  }
  if (launch_pid == 0) return seen;
  const std::set<std::string> ours{"sim_node", "reward_node", "actor_node", "learner_node", "run_recorder",
                                   "flight_report", "scripted_actor", "replay_node", "play"};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(90);
  while (std::chrono::steady_clock::now() < deadline) {
    const std::set<int> pids = tree(launch_pid);
    seen = Listening{};
    std::istringstream ss(output("ss -ltnpH 2>/dev/null"));
    for (std::string line; std::getline(ss, line);) {
      const size_t at = line.find("pid="), name = line.find("((\"");
      if (at == std::string::npos || name == std::string::npos || !pids.count(std::stoi(line.substr(at + 4)))) continue;
      const std::string exe = line.substr(name + 3, line.find('"', name + 3) - name - 3);
      if (only_nodes && !ours.count(exe)) continue;  // roslaunch's own master and rosout are not the launch file's
      std::istringstream f(line);
      std::string state, recvq, sendq, local;
      f >> state >> recvq >> sendq >> local;
      seen.lines.push_back(line);
      seen.pids.insert(std::stoi(line.substr(at + 4)));
      if (local.rfind("127.0.0.1:", 0) != 0 && local.rfind("[::1]:", 0) != 0) seen.exposed.push_back(line);
    }
    if (seen.pids.size() >= nodes) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  kill(launch_pid, SIGINT);
  for (int i = 0; i < 300 && kill(launch_pid, 0) == 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  if (kill(launch_pid, 0) == 0) kill(launch_pid, SIGKILL);
  return seen;
}

std::string launchCommand(const std::string& env, const std::string& launch_args, const fs::path& dir) {
  const int port = uav_dqn::freePort();
  return env + " ROS_MASTER_URI=http://localhost:" + std::to_string(port) + " sh -c 'echo $$ > " + (dir / "pid").string() +
         "; exec roslaunch -p " + std::to_string(port) + " uav_dqn " + launch_args + "' > " + (dir / "launch.log").string() +
         " 2>&1 &";
}

}  // namespace

TEST(Loopback, ADefaultRunListensOnLoopbackOnly) {
  const fs::path dir = fs::temp_directory_path() / ("uav_dqn_loopback_" + std::to_string(getpid()));
  fs::create_directories(dir);
  // The master and the nodes (rosout, sim, reward, actor, learner, recorder) all count here.
  const Listening seen = listenOf(
      launchCommand("env -u ROS_HOSTNAME ROS_IP=127.0.0.1 LD_PRELOAD=" + std::string(UAV_DQN_LOOPBACK_SHIM),
                    "train.launch algorithm:=" + std::string(UAV_DQN_SOURCE_DIR) + "/test/config/tiny.yaml max_iterations:=0 run_dir:=" +
                        (dir / "run").string(),
                    dir),
      (dir / "pid").string(), 7, false);
  EXPECT_GE(seen.pids.size(), 7u) << "fewer processes listen than the launch starts:\n" << seen.listing();
  EXPECT_TRUE(seen.exposed.empty()) << "listening beyond loopback:\n" << seen.listing();
  fs::remove_all(dir);
}

// Every launch file started the plain way, as the README's "use the workspace yourself" does: a
// roslaunch with ROS_IP=127.0.0.1 (or neither ROS_IP nor ROS_HOSTNAME set) and no shim in the
// environment: the launch file's own nodes listen on loopback only (the launch files preload the
// shim themselves). roslaunch's own master and rosout are not the launch file's to configure.
TEST(Loopback, EveryLaunchFileStartedPlainlyListensOnLoopbackOnly) {
  const fs::path dir = fs::temp_directory_path() / ("uav_dqn_loopback_plain_" + std::to_string(getpid()));
  const std::string tiny = std::string(UAV_DQN_SOURCE_DIR) + "/test/config/tiny.yaml";
  struct Case {
    std::string env, args;
    size_t nodes;
  };
  const std::vector<Case> cases{
      {"ROS_IP=127.0.0.1", "sim.launch", 2},
      {"", "sim.launch world:=random:3", 2},  // neither ROS_IP nor ROS_HOSTNAME
      {"ROS_IP=127.0.0.1", "fly.launch steps:=100000", 3},
      {"ROS_IP=127.0.0.1", "loop_bench.launch steps:=1000000", 3},
      {"ROS_IP=127.0.0.1", "evaluate.launch policy:=reactive flights:=1000 run_dir:=" + (dir / "flights").string(), 5},
      {"ROS_IP=127.0.0.1", "train.launch algorithm:=" + tiny + " max_iterations:=0 run_dir:=" + (dir / "run").string(), 5},
  };
  for (const Case& c : cases) {
    fs::remove_all(dir);
    fs::create_directories(dir);
    const Listening seen = listenOf(launchCommand("env -u ROS_HOSTNAME -u ROS_IP -u LD_PRELOAD -u UAV_DQN_BIND_ADDR " + c.env,
                                                  c.args, dir),
                                    (dir / "pid").string(), c.nodes, true);
    EXPECT_GE(seen.pids.size(), c.nodes) << c.args << ": fewer nodes listen than it starts:\n" << seen.listing()
                                         << std::ifstream(dir / "launch.log").rdbuf();
    EXPECT_TRUE(seen.exposed.empty()) << c.args << " (" << c.env << "): listening beyond loopback:\n" << seen.listing();
  }
  fs::remove_all(dir);
}

// A master's port: a connection's TIME_WAIT on its ephemeral port refuses a master's bind there
// (as it refused the reproduction's two masters in a CI run), so freePort and scripts/free_port.py
// draw below the ephemeral range and say such a port is not free.
TEST(FreePort, BelowTheEphemeralRangeAndNeverOneInTimeWait) {
  int ephemeral_low = 0;
  std::ifstream("/proc/sys/net/ipv4/ip_local_port_range") >> ephemeral_low;
  ASSERT_GT(ephemeral_low, 24000) << "this test expects an ephemeral range above 24000 (Linux's default)";

  // A connection closed by the client first: its ephemeral port stays in TIME_WAIT.
  const int server = socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(server, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  ASSERT_EQ(listen(server, 1), 0);
  socklen_t len = sizeof a;
  getsockname(server, reinterpret_cast<sockaddr*>(&a), &len);
  const int client = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_EQ(connect(client, reinterpret_cast<sockaddr*>(&a), sizeof a), 0);
  const int accepted = accept(server, nullptr, nullptr);
  sockaddr_in c{};
  len = sizeof c;
  getsockname(client, reinterpret_cast<sockaddr*>(&c), &len);
  const int waiting = ntohs(c.sin_port);
  close(client);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  close(accepted), close(server);
  ASSERT_GE(waiting, ephemeral_low);
  EXPECT_NE(output("ss -tanH state time-wait").find(":" + std::to_string(waiting) + " "), std::string::npos)
      << "the client's port " << waiting << " is not in TIME_WAIT";
  {  // what the master does: SO_REUSEADDR, and still refused
    const int s = socket(AF_INET, SOCK_STREAM, 0);
    const int one = 1;
    setsockopt(s, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
    sockaddr_in m{};
    m.sin_family = AF_INET;
    m.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    m.sin_port = htons(static_cast<uint16_t>(waiting));
    EXPECT_NE(bind(s, reinterpret_cast<sockaddr*>(&m), sizeof m), 0) << "a master could bind a port in TIME_WAIT";
    close(s);
  }
  EXPECT_FALSE(uav_dqn::portIsFree(waiting));
  const std::string script = std::string("/usr/bin/python3 ") + UAV_DQN_SOURCE_DIR + "/scripts/free_port.py";
  EXPECT_NE(std::system((script + " " + std::to_string(waiting)).c_str()), 0) << "free_port.py calls it free";

  for (int i = 0; i < 20; ++i) {
    const int p = uav_dqn::freePort();
    EXPECT_GE(p, 20000);
    EXPECT_LT(p, ephemeral_low);
    EXPECT_TRUE(uav_dqn::portIsFree(p)) << p;
    EXPECT_EQ(std::system((script + " " + std::to_string(p)).c_str()), 0) << "free_port.py calls " << p << " taken";
    const int q = std::stoi(output(script));
    EXPECT_GE(q, 20000);
    EXPECT_LT(q, ephemeral_low);
  }
}

// Several hosts, on this machine (scripts/two_hosts.sh): two network namespaces joined by a veth
// pair, the master and the learner on one with ROS_IP set to its address, two agents on the other
// with theirs; both agents' experience reaches the learner, its weights reach both actors, every
// node listens on its host's address or loopback only, and the namespaces are gone afterwards.
TEST(TwoHosts, AgentsOnAnotherHostTrainTheLearnerAndNothingElseReachesThem) {
  if (geteuid() != 0) GTEST_SKIP() << "two_hosts: network namespaces need root";
  const std::string probe = "uavdqn_probe" + std::to_string(getpid());
  // Made, entered (ip netns exec remounts /: a chroot or an unprivileged container refuses that
  // with "mount --make-rslave / failed"), removed; any step failing is a reason to skip.
  const std::string why = output("ip netns add " + probe + " 2>&1 && ip netns exec " + probe + " true 2>&1; rc=$?; ip netns del " +
                                 probe + " > /dev/null 2>&1; echo rc=$rc");
  if (why.find("rc=0") == std::string::npos || why.find("failed") != std::string::npos)
    GTEST_SKIP() << "two_hosts: this machine cannot make and enter network namespaces: " << why;
  const std::string before = output("ip netns list");
  const fs::path out = fs::temp_directory_path() / ("uav_dqn_two_hosts_" + std::to_string(getpid()));
  const std::string log = output("bash " + std::string(UAV_DQN_SOURCE_DIR) + "/scripts/two_hosts.sh --iterations 1500 --out " +
                                 out.string() + " 2>&1; echo rc=$?");
  EXPECT_NE(log.find("two_hosts: agents=2 iterations=1500 experience_from=2 weights_to=2 ok=yes\nrc=0"),
            std::string::npos)
      << log << "\n(the logs are in " << out << ")";
  EXPECT_EQ(output("ip netns list"), before) << "the script left a namespace behind";
  if (!HasFailure()) fs::remove_all(out);
}
