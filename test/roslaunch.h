// roslaunch for the tests that run whole launches: each on a master of its own (a free port), for
// at most a given number of seconds, its output captured; several at a time with roslaunchAll.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "common/free_port.h"
#include "file_text.h"

struct LaunchResult {
  int status;       // roslaunch's exit status: 124 when it still ran at the timeout, -1 when killed
  std::string log;  // its output, stdout and stderr
};

// The shell command that runs `roslaunch ARGS` (a package and a launch file, or a launch file's
// path, then its arguments) on PORT for at most timeout_s seconds, its output in LOG. The shell
// execs timeout, so a signal to the shell's pid reaches timeout, which passes it on to roslaunch.
inline std::string roslaunchCommand(const std::string& args, int port, int timeout_s, const std::filesystem::path& log) {
  const std::string p = std::to_string(port);
  return "ROS_MASTER_URI=http://localhost:" + p + " exec timeout " + std::to_string(timeout_s) + " roslaunch -p " + p +
         " " + args + " > " + log.string() + " 2>&1";
}

// Runs the launch on PORT; should the port be taken before its master bound it (then nothing had
// started), again on another free one.
inline LaunchResult roslaunchOn(const std::string& args, int port, int timeout_s) {
  for (int attempt = 0;; ++attempt, port = uav_dqn::freePort()) {
    const std::filesystem::path log = std::filesystem::temp_directory_path() /
                                      ("uav_dqn_launch_" + std::to_string(getpid()) + "_" + std::to_string(port) + ".log");
    const int status = std::system(roslaunchCommand(args, port, timeout_s, log).c_str());
    LaunchResult r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, fileText(log)};
    std::filesystem::remove(log);
    if (attempt == 2 || r.log.find("Unable to start XML-RPC server, port " + std::to_string(port) + " is already in use") ==
                            std::string::npos)
      return r;
  }
}

inline LaunchResult roslaunch(const std::string& args, int timeout_s) {
  return roslaunchOn(args, uav_dqn::freePort(), timeout_s);
}

// Each launch of `args` as above, as many at a time as there are cores (at least two); the results
// in the order of `args`. For launches that do not time their pipelines.
inline std::vector<LaunchResult> roslaunchAll(const std::vector<std::string>& args, int timeout_s) {
  std::set<int> distinct;  // each port was free when drawn; distinct, so no two masters share one
  while (distinct.size() < args.size()) distinct.insert(uav_dqn::freePort());
  const std::vector<int> ports(distinct.begin(), distinct.end());
  std::vector<LaunchResult> results(args.size());
  std::atomic<size_t> next{0};
  std::vector<std::thread> workers;
  const size_t parallel = std::min<size_t>(args.size(), std::max(2u, std::thread::hardware_concurrency()));
  for (size_t w = 0; w < parallel; ++w)
    workers.emplace_back([&] {
      for (size_t i = next++; i < args.size(); i = next++) results[i] = roslaunchOn(args[i], ports[i], timeout_s);
    });
  for (std::thread& t : workers) t.join();
  return results;
}
