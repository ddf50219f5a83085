// A shell command's exit status (as pclose returns it: the exit code is status >> 8) and its
// output, stdout and stderr together: for the tests that run the scripts and tools as a user does.
#pragma once

#include <cstdio>
#include <string>
#include <utility>

inline std::pair<int, std::string> runCommand(const std::string& cmd) {
  std::string out;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  char buf[4096];
  while (p && std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = p ? pclose(p) : -1;
  return {status, out};
}
