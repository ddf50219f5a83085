// The experiment scripts' own logic, without ROS: scripts/stats.py, the one implementation behind
// every verdict, against hand-computed values (test/test_stats.py: t quantiles, the interval over
// seeds and their shared starts, the ratio's delta method, Holm, the verdict's edges).
#include <gtest/gtest.h>

#include <string>

#include "run_command.h"


TEST(Stats, TheStatisticsMatchHandComputedValues) {
  const auto [status, log] = runCommand("/usr/bin/python3 " + std::string(UAV_DQN_SOURCE_DIR) + "/test/test_stats.py");
  EXPECT_EQ(status, 0) << log;
  EXPECT_NE(log.find("\nOK"), std::string::npos) << log;
}
