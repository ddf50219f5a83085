// The fault benchmark's short version: the learner and the recorder each killed with SIGKILL at a
// random moment of a short training run; the run must be continued to its end the README's way
// (resume from the last checkpoint; the recorder respawns), with nothing before the checkpoint
// lost, every bag readable and no process left (scripts/fault_bench.sh; 20 trials: README). The two
// trials run side by side, on masters of their own.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>

TEST(FaultBench, LearnerAndRecorderKillsAreSurvived) {
  const std::string cmd = "bash " + std::string(UAV_DQN_SOURCE_DIR) +
                          "/scripts/fault_bench.sh --trials 2 --jobs 2 --iterations 1500 --nodes 'learner run_recorder' 2>&1";
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[1024];
  while (p && std::fgets(buf, sizeof buf, p)) out += buf;
  const int status = p ? pclose(p) : -1;
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("fault_bench: trials=2 survived=2 lost_updates_max=0 unreadable_bags=0 orphans=0"),
            std::string::npos)
      << out;
}
